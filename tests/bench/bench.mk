# tests/bench/bench.mk - the bench's firmware image and the bench's script tests (bench-quick,
# and retained.sh's quick set: retained.csv).
#
# bench_fw.elf links the shading kernels, triangle setup, the driver and HAL (added by the
# TARGET_PROGS rule) and the board's runtime (on qemu-virt: the rasterizer model); not the
# firmware's main program or link. It is a program, not a test: without a scene blob it
# exits 1 (host-tools/bench/run.sh loads one). This fragment is read after firmware/*/*.mk, so
# FW_SRC is complete here; until the kernels (firmware/shade/tri.c) are part of it there is
# nothing to benchmark and neither the image nor the test is defined.
ifneq ($(filter firmware/shade/tri.c,$(FW_SRC)),)
BENCH_FW_READY := 1
TARGET_PROGS += bench_fw
bench_fw_SRC = tests/bench/bench_fw.c \
               $(filter firmware/fixed/% firmware/shade/% firmware/setup/%,$(FW_SRC))
# Frames up to 1280 x 192 and 2048 x 6 (colour, depth, RGB copy) fit in 8 MiB of DMA pool.
bench_fw_CFLAGS = -DCONFIG_DMA_POOL_BYTES='(8u << 20)'

SCRIPT_TESTS += tests/bench/quick.sh tests/bench/retained.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/bench $(BUILD)/tests/bench_fw.elf $(HOSTBUILD)/tristream \
                    $(FIRMWARE_ELF)
endif
