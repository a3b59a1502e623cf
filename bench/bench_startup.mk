# bench_startup times the zoomcal binary as a process: it must be built first.
BENCH_EXTRA += $(BUILD)/bin/zoomcal
