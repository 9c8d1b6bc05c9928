# examples/: users' own domains, end to end (docs/own-domain.md). The warehouse's action types
# (pick, drop) are a shared object that the harness loads by the path its bindings file gives;
# built with the library's warning contract, against libsubgoal's headers and shared object.
WAREHOUSE_TYPES_SO := $(BUILD)/examples/warehouse/libwarehouse_types.so
BUILD_TARGETS += $(WAREHOUSE_TYPES_SO)

$(WAREHOUSE_TYPES_SO): examples/warehouse/warehouse_types.c $(SG_SO)
	@mkdir -p $(@D)
	$(CC) $(WARN) $(OPT) -fPIC -shared -I$(SG_INC) $(DEPFLAGS) $< -o $@ \
	    -L$(BUILD)/lib -lsubgoal -lm -Wl,-rpath,'$$ORIGIN/../../lib'
