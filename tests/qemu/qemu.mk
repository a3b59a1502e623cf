# `make qemu-test`: libzoomcal cross-built for the Cortex-M4F (the `make cross` archive), run
# under qemu-system-arm -M mps2-an386 with semihosting, checked against the host's results
# (tests/qemu/target_main.c). Part of `make test` when qemu-system-arm is installed.
QEMU_SYSTEM_ARM := $(shell command -v qemu-system-arm 2>/dev/null)
QEMU_DIR := $(BUILD)/qemu
QEMU_CROSS_LIB := $(BUILD)/cross/libzoomcal.a
QEMU_GEN := $(QEMU_DIR)/gen_vectors
QEMU_VECTORS := $(QEMU_DIR)/vectors.h
QEMU_ELF := $(QEMU_DIR)/zoomcal-test.elf
QEMU_TIMEOUT ?= 120
QEMU_TARGET_FLAGS := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -DZC_REAL_FLOAT \
	-std=c99 $(WARN) -Os -g -ffreestanding
QEMU_TABLE := tables/kth-table10.c
QEMU_SRCS := tests/qemu/target_main.c tests/qemu/startup.c $(QEMU_TABLE)
QEMU_HDRS := tests/qemu/target.h tests/qemu/vectors_def.h tables/kth-table10.h

$(QEMU_GEN): tests/qemu/gen_vectors.c tests/qemu/vectors_def.h $(QEMU_TABLE) $(LIB_A) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LIB_INC) -Itests/qemu -Itables -o $@ $< $(QEMU_TABLE) $(LIB_A) $(LDFLAGS) -lm

$(QEMU_VECTORS): $(QEMU_GEN)
	$(QEMU_GEN) $@

$(QEMU_ELF): $(QEMU_SRCS) $(QEMU_HDRS) tests/qemu/mps2_an386.ld $(QEMU_VECTORS) $(QEMU_CROSS_LIB)
	$(CROSS_CC) $(QEMU_TARGET_FLAGS) $(LIB_INC) -Itests/qemu -Itables -I$(QEMU_DIR) -nostartfiles \
	  -T tests/qemu/mps2_an386.ld -Wl,--gc-sections -o $@ $(QEMU_SRCS) $(QEMU_CROSS_LIB) -lm -lc -lgcc

.PHONY: qemu-test
qemu-test: $(QEMU_ELF)
	timeout --kill-after=5 $(QEMU_TIMEOUT) qemu-system-arm -M mps2-an386 -nographic -monitor none \
	  -serial none -semihosting-config enable=on,target=native -kernel $<

# In the plain variant only: the target's code is the same cross-built archive in both (the
# sanitizers do not apply to it), and the host library that writes the expected vectors is
# tested under the sanitizers by its own suites.
ifneq ($(QEMU_SYSTEM_ARM),)
ifeq ($(SAN),0)
TEST_EXTRA += qemu-test
endif
endif
