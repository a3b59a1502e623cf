# tables/: the zoom/focus table format's tests in the float build, and the generated tables.
#
# lib's table code also runs with -DZC_REAL_FLOAT on the host: tests/lib/test_table.c is built
# a second time against a float build of lib, so `make test` checks both precisions.
FLOAT_OBJ := $(BUILD)/obj-float
FLOAT_LIB_OBJS := $(LIB_SRCS:%.c=$(FLOAT_OBJ)/%.o)

$(FLOAT_OBJ)/lib/%.o: lib/%.c $(MAKEFILE_LIST) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -DZC_REAL_FLOAT $(LIB_INC) -Ilib/src -c $< -o $@

$(FLOAT_OBJ)/tests/lib/%.o: tests/lib/%.c | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -DZC_REAL_FLOAT $(LIB_INC) $(CMOCKA_CFLAGS) -c $< -o $@

$(BUILD)/tests/lib-float/test_table: $(FLOAT_OBJ)/tests/lib/test_table.o $(FLOAT_LIB_OBJS)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(CMOCKA_LIBS) -lm

TEST_BINS += $(BUILD)/tests/lib-float/test_table
