# calibrate/: libFuzzer builds of the C++ harnesses over the host core
# (tests/fuzz/fuzz_calib_*.cpp). The top-level fuzz rule builds C harnesses only; these are
# compiled with clang++ against the whole host core and lib, instrumented for the fuzzer.
# `make test` replays their corpus with gcc through the top-level replay rule.
# (FUZZ_DIR is defined after the fragments are included, hence $(BUILD)/fuzz.)
FUZZ_CAL_FLAGS := -g -O1 -fsanitize=fuzzer-no-link,address,undefined
FUZZ_CAL_OBJS := $(CAL_SRCS:%.cpp=$(BUILD)/fuzz/obj/%.o) $(LIB_SRCS:%.c=$(BUILD)/fuzz/obj/%.o) \
	$(FW_CORE_SRCS:%.c=$(BUILD)/fuzz/obj/%.o)

$(BUILD)/fuzz/obj/firmware_tools/%.o: firmware_tools/%.c | $(DEPS)
	@mkdir -p $(@D)
	clang -std=c99 $(FUZZ_CAL_FLAGS) $(LIB_INC) $(FW_INC) -c $< -o $@

$(BUILD)/fuzz/obj/lib/%.o: lib/%.c | $(DEPS)
	@mkdir -p $(@D)
	clang -std=c99 $(FUZZ_CAL_FLAGS) $(LIB_INC) -Ilib/src -c $< -o $@

$(BUILD)/fuzz/obj/calibrate/%.o: calibrate/%.cpp | $(DEPS)
	@mkdir -p $(@D)
	clang++ -std=c++17 $(FUZZ_CAL_FLAGS) $(LIB_INC) $(CAL_INC) $(HOST_CFLAGS) -c $< -o $@

$(BUILD)/fuzz/fuzz_calib_%: tests/fuzz/fuzz_calib_%.cpp $(FUZZ_CAL_OBJS) | $(DEPS)
	@mkdir -p $(@D)
	clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined $(LIB_INC) $(CAL_INC) $(HOST_CFLAGS) \
	  -o $@ $< $(FUZZ_CAL_OBJS) $(PEER_LIBS) $(HOST_LIBS) -lm

# End-to-end command-line checks, run by `make test` in both variants.
.PHONY: calibrate-cli-test
TEST_EXTRA += calibrate-cli-test
calibrate-cli-test: $(BUILD)/bin/zoomcal
	@tests/calibrate/cli_calibrate.sh $(BUILD)/bin/zoomcal
