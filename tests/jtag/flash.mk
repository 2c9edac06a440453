# tests/jtag/flash.mk: putting firmware and bitstreams on the FPGA boards, and the JTAG tests.
#
#   make flash BOARD=arty-a7|ulx3s [FLASH_ELF=path.elf]   load into RAM over JTAG, verify, start
#   make bitstream BOARD=... BITSTREAM=soc.bit             configure the FPGA (SRAM, volatile)
#   make bitstream-spi BOARD=... BITSTREAM=soc.bit         write the bitstream to SPI flash
#   make flash-spi BOARD=...                               write firmware.bin to SPI flash at
#                                                          BOARD_FW_FLASH_OFFSET (persistent)
# The OpenOCD command line lives in tests/jtag/openocd-load (one line for every board);
# OPENOCD_ADAPTER=cfg swaps the board's USB adapter for another one (the tests use
# tests/jtag/remote_bitbang.cfg and tests/jtag/jtag_model).
FLASH_ELF       ?= $(BUILD)/firmware.elf
OPENOCD_ADAPTER ?=
OPENFPGALOADER  ?= openFPGALoader
# How openFPGALoader finds the board: its board name (cable and FPGA part). The tests swap in
# "-c xvc-client --ip 127.0.0.1 --port N" (tests/jtag/jtag_model --xvc), like OPENOCD_ADAPTER.
OPENFPGALOADER_CABLE ?= -b $(OPENFPGALOADER_BOARD)
DEPS_PKGS       += openocd openfpgaloader

.PHONY: flash flash-spi bitstream bitstream-spi
flash: $(FLASH_ELF)
	$(Q)CROSS=$(CROSS) OPENOCD_ADAPTER=$(OPENOCD_ADAPTER) tests/jtag/openocd-load $(BOARD_DIR) $<

# openFPGALoader needs a board name from board.mk; qemu-virt has none.
define need_fpga_board
	$(Q)[ -n "$(OPENFPGALOADER_BOARD)" ] || { echo "$@: board '$(BOARD)' has no FPGA (no OPENFPGALOADER_BOARD in $(BOARD_DIR)/board.mk)" >&2; exit 2; }
endef
define need_bitstream
	$(Q)[ -n "$(BITSTREAM)" ] && [ -f "$(BITSTREAM)" ] || { echo "$@: give the gateware's bitstream: make $@ BOARD=$(BOARD) BITSTREAM=path/to/soc.bit (it is built outside this repository, see $(BOARD_DIR)/README.md)" >&2; exit 2; }
endef

bitstream:
	$(need_fpga_board)
	$(need_bitstream)
	$(Q)$(OPENFPGALOADER) $(OPENFPGALOADER_CABLE) $(BITSTREAM)

bitstream-spi:
	$(need_fpga_board)
	$(need_bitstream)
	$(Q)$(OPENFPGALOADER) $(OPENFPGALOADER_CABLE) -f --verify $(BITSTREAM)

# The SoC's boot ROM copies this image from SPI flash to RAM at reset (boards/*/README.md).
flash-spi: $(BUILD)/firmware.bin
	$(need_fpga_board)
	$(Q)n=$$(stat -c %s $<); [ $$n -le $$(($(BOARD_FW_FLASH_MAX))) ] || { echo "$@: $< is $$n bytes; the boot ROM copies at most $(BOARD_FW_FLASH_MAX)" >&2; exit 2; }
	$(Q)$(OPENFPGALOADER) $(OPENFPGALOADER_CABLE) -f --verify -o $(BOARD_FW_FLASH_OFFSET) \
	    --file-type bin $<

# --- tests ---------------------------------------------------------------------------------
HOST_PROGS += jtag_model
jtag_model_SRC := tests/jtag/jtag_model.c tests/jtag/tap.c tests/jtag/dm.c

# The image the JTAG tests load through the model and then boot in QEMU (qemu-virt).
TARGET_TESTS += jtag_boot
jtag_boot_SRC := tests/jtag/jtag_boot.c

SCRIPT_TESTS += tests/jtag/run.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/jtag_model $(BUILD)/tests/jtag_boot.elf

HOST_TESTS += test_jtag_model
test_jtag_model_SRC := tests/jtag/test_jtag_model.c tests/jtag/tap.c tests/jtag/dm.c \
                       tests/target/check.c
