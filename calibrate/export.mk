# calibrate/: the exports (RESULT.yaml, `zoomcal export`) checked end to end through the real
# binary and read back with the peers' own libraries (Python cv2, PyYAML, mrcal, jsonschema).
.PHONY: calibrate-export-test
TEST_EXTRA += calibrate-export-test
calibrate-export-test: $(BUILD)/bin/zoomcal
	@ZC_SHARED_DIR=$(abspath $(CURDIR)/../shared) tests/calibrate/cli_export.sh $(BUILD)/bin/zoomcal
