# calibrate/table: `zoomcal table export` (ulens, lensfun) end to end through the real binary,
# the Unreal lens file validated with python3-jsonschema and checked with Python's json module.
.PHONY: calibrate-table-export-test
TEST_EXTRA += calibrate-table-export-test
calibrate-table-export-test: $(BUILD)/bin/zoomcal
	@tests/calibrate/cli_table_export.sh $(BUILD)/bin/zoomcal
