# firmware_tools: the test suite that runs the built tools (missing-device errors) needs them.
TEST_EXTRA += $(FW_TOOLS)
