# The README's shell examples, run as written by `make test` (plain variant only: they exercise the
# command line, which the other checks already run under the sanitizers).
.PHONY: readme-test
ifeq ($(SAN),0)
TEST_EXTRA += readme-test
endif
readme-test: $(BUILD)/bin/zoomcal $(FW_TOOLS)
	@tests/readme/run_readme.sh README.md $(BUILD)
