# libsubgoal/shim: Eigen (C++17) behind a C ABI for the host learner -> build/lib/libsubgoal_shim.so.
# Host code (host.cpp) is optimised with NDEBUG; the onboard accumulator (onboard.cpp) is built
# with EIGEN_NO_MALLOC and assertions on, so any heap use in it aborts the C test.
SHIM_DIR      := libsubgoal/shim
SHIM_SO       := $(BUILD)/lib/libsubgoal_shim.so
SHIM_CXXFLAGS := -std=c++17 -Wall -Wextra -Wpedantic -Werror -O2 -g -fPIC -I$(SHIM_DIR)/include \
                 -isystem /usr/include/eigen3
SHIM_OBJ      := $(BUILD)/obj-pic/shim/host.o $(BUILD)/obj-pic/shim/onboard.o
SHIM_TEST     := $(BUILD)/tests/test_shim

BUILD_TARGETS += $(SHIM_SO)
C_TEST_BINS   += $(SHIM_TEST)

$(BUILD)/obj-pic/shim/host.o: $(SHIM_DIR)/src/host.cpp
	@mkdir -p $(@D)
	$(CXX) $(SHIM_CXXFLAGS) -DNDEBUG $(DEPFLAGS) -c $< -o $@

$(BUILD)/obj-pic/shim/onboard.o: $(SHIM_DIR)/src/onboard.cpp
	@mkdir -p $(@D)
	$(CXX) $(SHIM_CXXFLAGS) -DEIGEN_NO_MALLOC $(DEPFLAGS) -c $< -o $@

$(SHIM_SO): $(SHIM_OBJ)
	@mkdir -p $(@D)
	$(CXX) -shared -o $@ $^ -Wl,--no-undefined -lstdc++ -lm

$(SHIM_TEST): $(SHIM_DIR)/tests/test_shim.c $(SHIM_SO)
	@mkdir -p $(@D)
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -g -O1 -I$(SHIM_DIR)/include -Itests/c \
	  $(DEPFLAGS) $< -L$(BUILD)/lib -l:libsubgoal_shim.so -Wl,-rpath,$(abspath $(BUILD)/lib) -lm -o $@

include harness/learn.mk

# The same C test against the shim sources built with AddressSanitizer and UBSan (Eigen included).
SHIM_SAN_TEST := $(BUILD)/tests/test_shim_san
C_TEST_BINS   += $(SHIM_SAN_TEST)
SHIM_SAN      := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer

$(SHIM_SAN_TEST): $(SHIM_DIR)/tests/test_shim.c $(SHIM_DIR)/src/host.cpp $(SHIM_DIR)/src/onboard.cpp \
                  $(SHIM_DIR)/include/subgoal_shim.h
	@mkdir -p $(BUILD)/obj-san/shim
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -g -O1 $(SHIM_SAN) -I$(SHIM_DIR)/include -Itests/c \
	  -c $< -o $(BUILD)/obj-san/shim/test_shim.o
	$(CXX) $(filter-out -O2,$(SHIM_CXXFLAGS)) -O1 $(SHIM_SAN) -c $(SHIM_DIR)/src/host.cpp \
	  -o $(BUILD)/obj-san/shim/host.o
	$(CXX) $(filter-out -O2,$(SHIM_CXXFLAGS)) -O1 $(SHIM_SAN) -DEIGEN_NO_MALLOC \
	  -c $(SHIM_DIR)/src/onboard.cpp -o $(BUILD)/obj-san/shim/onboard.o
	$(CXX) $(SHIM_SAN) $(BUILD)/obj-san/shim/test_shim.o $(BUILD)/obj-san/shim/host.o \
	  $(BUILD)/obj-san/shim/onboard.o -lm -o $@
