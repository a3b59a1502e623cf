# calibrate/report: the HTML report rendered in headless Chromium (tests/calibrate/report_browser.sh),
# run by `make test` in both variants: the plain one with the browser, the sanitized one up to
# the report's own checks (every report subcommand runs sanitized; the browser and the
# screenshot's statistics, which are not the project's code, once). The script skips with a
# message when Chromium cannot start.
.PHONY: calibrate-report-browser-test
TEST_EXTRA += calibrate-report-browser-test
ifeq ($(SAN),1)
calibrate-report-browser-test: $(BUILD)/bin/zoomcal
	@tests/calibrate/report_browser.sh $(BUILD)/bin/zoomcal -
else
calibrate-report-browser-test: $(BUILD)/bin/zoomcal $(BUILD)/tests/report_png_stats
	@tests/calibrate/report_browser.sh $(BUILD)/bin/zoomcal $(BUILD)/tests/report_png_stats
endif

$(BUILD)/tests/report_png_stats: tests/calibrate/report_png_stats.cpp | $(DEPS)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(HOST_CFLAGS) -o $@ $< $(LDFLAGS) -lopencv_imgcodecs -lopencv_imgproc -lopencv_core
