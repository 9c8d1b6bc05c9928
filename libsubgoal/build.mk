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

# The file helper (subgoal/model_file.h): the one part that uses stdio, in its own archive so
# that the core archive stays free of it; `pkg-config --libs subgoal` lists both.
SG_FILE_SRC := $(sort $(wildcard libsubgoal/file/*.c))
SG_FILE_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(SG_FILE_SRC))
SG_FILE_LIB := $(BUILD)/lib/libsubgoal_file.a

BUILD_TARGETS += $(SG_FILE_LIB)

$(BUILD)/obj/libsubgoal/%.o: libsubgoal/%.c
	@mkdir -p $(@D)
	$(CC) $(SG_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/obj-pic/libsubgoal/%.o: libsubgoal/%.c
	@mkdir -p $(@D)
	$(CC) $(SG_CFLAGS) -fPIC $(DEPFLAGS) -c $< -o $@

$(SG_LIB): $(SG_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(SG_FILE_LIB): $(SG_FILE_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(SG_SO): $(SG_PIC_OBJ)
	@mkdir -p $(@D)
	$(CC) -shared -o $@ $^ -lm -Wl,--no-undefined

# No heap in libsubgoal: none of its objects may even reference the allocator; the core's
# objects no stdio either (files are the file helper's, libsubgoal_file.a, which has no heap).
SG_HEAP_FNS  := malloc|calloc|realloc|free|aligned_alloc|posix_memalign
SG_STDIO_FNS := fopen|fdopen|freopen|fclose|fread|fwrite|fgetc|getc|fputc|putc|fgets|fputs|puts|putchar|printf|fprintf|vprintf|vfprintf|perror|fflush|stdin|stdout|stderr
.PHONY: check-heap
check-heap: $(SG_LIB) $(SG_FILE_LIB)
	@bad=$$(nm -u $(SG_OBJ) $(SG_FILE_OBJ) | grep -wE '$(SG_HEAP_FNS)' | sort -u); \
	if [ -n "$$bad" ]; then echo "check-heap: libsubgoal references the heap: $$bad"; exit 1; fi; \
	bad=$$(nm -u $(SG_OBJ) | grep -wE '$(SG_STDIO_FNS)' | sort -u); \
	if [ -n "$$bad" ]; then echo "check-heap: the core libsubgoal.a references stdio: $$bad"; exit 1; fi; \
	echo "check-heap: libsubgoal objects reference no heap functions, the core's no stdio"

# `make install PREFIX=...`: headers (the LCM message structs too: subgoal/messages.h includes
# them; they need LCM's header lcm/lcm_coretypes.h), the static libraries and a pkg-config file.
.PHONY: install
install: $(SG_LIB) $(SG_FILE_LIB)
	install -d $(DESTDIR)$(PREFIX)/include/subgoal/lcm $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(SG_INC)/subgoal/*.h $(DESTDIR)$(PREFIX)/include/subgoal/
	install -m 644 $(SG_INC)/subgoal/lcm/*.h $(DESTDIR)$(PREFIX)/include/subgoal/lcm/
	install -m 644 $(SG_LIB) $(SG_FILE_LIB) $(DESTDIR)$(PREFIX)/lib/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(SG_VERSION)|g' libsubgoal/subgoal.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/subgoal.pc

SG_VERSION := $(shell sed -n 's/^\#define SG_VERSION_\(MAJOR\|MINOR\|PATCH\) \([0-9]*\)/\2/p' $(SG_INC)/subgoal/base.h | paste -sd.)

# The Eigen shim of the learner (C++; host side only, not part of the firmware library).
include libsubgoal/shim/build.mk

# sg_controller, the onboard LCM loop (a program on libsubgoal.a + liblcm).
include libsubgoal/controller/build.mk
