# firmware_tools: the test suite that runs the built tools (missing-device errors) needs them.
TEST_EXTRA += $(FW_TOOLS)
# ... and runs them: not before they are linked (a relink while it runs fails it with exit 127).
$(BUILD)/tests/firmware_tools/test_tools.ran: $(FW_TOOLS)

# The monitor benchmark runs GSL's 2-D interpolation as its peer: the generic .c bench
# rule does not link GSL, so this explicit rule (which takes precedence) adds it.
$(BUILD)/bench/bench_fw_monitor: bench/bench_fw_monitor.c $(FW_A) $(LIB_A) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $(LIB_INC) $(FW_INC) $(GSL_CFLAGS) -o $@ $< $(FW_A) $(LIB_A) $(FW_LIBS) $(GSL_LIBS) -lm
