# bench/bench_adjust runs mrcal's optimizer beside zoomcal's adjustment and OpenCV's
# (libmrcal-dev; Debian ships no mrcal.pc, so the library is named directly).
$(BUILD)/bench/bench_adjust: HOST_LIBS += -lmrcal
