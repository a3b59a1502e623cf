# tests/calibrate: end-to-end command-line checks of target, render, detect and jitter, run by
# `make test` in both variants.
.PHONY: targets-cli-test
TEST_EXTRA += targets-cli-test
targets-cli-test: $(BUILD)/bin/zoomcal
	@tests/calibrate/cli_targets.sh $(BUILD)/bin/zoomcal
