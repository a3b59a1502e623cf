# bench/bench_lensfun: zoomcal's tables beside lensfun's interpolation on lensfun's database
# (Debian liblensfun-dev, liblensfun-data-v1).
LENSFUN_CFLAGS := $(shell $(PKG_CONFIG) --cflags lensfun 2>/dev/null)
LENSFUN_LIBS := $(shell $(PKG_CONFIG) --libs lensfun 2>/dev/null || echo -llensfun)
$(BUILD)/bench/bench_lensfun: HOST_CFLAGS += $(LENSFUN_CFLAGS)
$(BUILD)/bench/bench_lensfun: HOST_LIBS += $(LENSFUN_LIBS)
