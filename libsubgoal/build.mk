# libsubgoal: the onboard C99 library. Static library for firmware, shared object for the harness
# (cffi), both from the same sources. Other parts add sources by appending to SG_EXTRA_SRC.
SG_INC      := libsubgoal/include
SG_SRC      := $(sort $(wildcard libsubgoal/src/*.c)) $(SG_EXTRA_SRC)
SG_CFLAGS   := $(WARN) $(OPT) -I$(SG_INC) -Ilibsubgoal/src $(SG_EXTRA_CFLAGS)
SG_OBJ      := $(patsubst %.c,$(BUILD)/obj/%.o,$(SG_SRC))
SG_PIC_OBJ  := $(patsubst %.c,$(BUILD)/obj-pic/%.o,$(SG_SRC))
SG_LIB      := $(BUILD)/lib/libsubgoal.a
SG_SO       := $(BUILD)/lib/libsubgoal.so

BUILD_TARGETS += $(SG_LIB) $(SG_SO)

$(BUILD)/obj/libsubgoal/%.o: libsubgoal/%.c
	@mkdir -p $(@D)
	$(CC) $(SG_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/obj-pic/libsubgoal/%.o: libsubgoal/%.c
	@mkdir -p $(@D)
	$(CC) $(SG_CFLAGS) -fPIC $(DEPFLAGS) -c $< -o $@

$(SG_LIB): $(SG_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(SG_SO): $(SG_PIC_OBJ)
	@mkdir -p $(@D)
	$(CC) -shared -o $@ $^ -lm -Wl,--no-undefined

# No heap in libsubgoal: none of its objects may even reference the allocator.
.PHONY: check-heap
check-heap: $(SG_LIB)
	@bad=$$(nm -u $(SG_OBJ) | grep -wE 'malloc|calloc|realloc|free|aligned_alloc|posix_memalign' | sort -u); \
	if [ -n "$$bad" ]; then echo "check-heap: libsubgoal references the heap: $$bad"; exit 1; fi; \
	echo "check-heap: libsubgoal objects reference no heap functions"

# `make install PREFIX=...`: headers, static library and a pkg-config file for firmware builds.
.PHONY: install
install: $(SG_LIB)
	install -d $(DESTDIR)$(PREFIX)/include/subgoal $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(SG_INC)/subgoal/*.h $(DESTDIR)$(PREFIX)/include/subgoal/
	install -m 644 $(SG_LIB) $(DESTDIR)$(PREFIX)/lib/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(SG_VERSION)|g' libsubgoal/subgoal.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/subgoal.pc

SG_VERSION := $(shell sed -n 's/^\#define SG_VERSION_\(MAJOR\|MINOR\|PATCH\) \([0-9]*\)/\2/p' $(SG_INC)/subgoal/base.h | paste -sd.)

# The Eigen shim of the learner (C++; host side only, not part of the firmware library).
include libsubgoal/shim/build.mk

# sg_controller, the onboard LCM loop (a program on libsubgoal.a + liblcm).
include libsubgoal/controller/build.mk
