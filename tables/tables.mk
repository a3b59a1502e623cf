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

# Generated tables: tables/NAME.csv -> tables/NAME.zct, tables/NAME.c, tables/NAME.h, by
# build/bin/zoomcal (rebuilt when the CSV or the builder changes). The outputs are committed;
# SOURCE_DATE_EPOCH (the CSV's last commit, else its mtime) keeps them byte-identical across
# rebuilds. Only the plain build (BUILD=build) regenerates them; other variants (build/san)
# use them as sources.
TABLES_CSV := $(wildcard tables/*.csv)
TABLES_ZCT := $(TABLES_CSV:.csv=.zct)

ifeq ($(BUILD),build)
tables/%.zct tables/%.c tables/%.h: tables/%.csv $(CAL_BIN)
	e=$$(git log -1 --format=%ct -- $< 2>/dev/null); \
	SOURCE_DATE_EPOCH=$${e:-$$(stat -c %Y $<)} $(CAL_BIN) table build --quiet --grid $< \
	  -o tables/$*.zct --emit-c tables/$*.c
endif

ALL_EXTRA += $(TABLES_ZCT)

# The generated C of the paper's Table 10, compiled as firmware would (C99, -Werror) and linked
# into tests/calibrate/test_table_emit, which checks it against the .zct and a fresh build.
$(BUILD)/obj/tables/%.o: tables/%.c tables/%.h | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/tests/calibrate/test_table_emit: $(BUILD)/obj/tables/kth-table10.o

# `zoomcal table import-lensfun` (calibrate/table/import_lensfun.cpp) reads lensfun's database
# (Debian liblensfun-dev, liblensfun-data-v1): every host program linking calibrate's core
# links lensfun too.
HOST_LIBS += -llensfun
