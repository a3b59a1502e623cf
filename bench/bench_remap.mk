# bench/bench_remap also times lib's portable sampler: remap.c compiled a second time with
# ZC_NO_DISPATCH (no AVX2 copy) and its public names prefixed zcb_, linked beside the library.
REMAP_PORTABLE_O := $(BUILD)/obj/bench/remap_portable.o
REMAP_RENAMES := $(foreach f,work_size init rows source_coords,-Dzc_remap_$(f)=zcb_remap_$(f))
$(REMAP_PORTABLE_O): lib/src/remap.c $(MAKEFILE_LIST) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -O3 -DZC_NO_DISPATCH $(REMAP_RENAMES) $(LIB_INC) -Ilib/src -c $< -o $@
$(BUILD)/bench/bench_remap: $(REMAP_PORTABLE_O)
$(BUILD)/bench/bench_remap: HOST_LIBS := $(REMAP_PORTABLE_O) $(LIB_A) $(HOST_LIBS)
