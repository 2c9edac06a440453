# Makefile: the one build of the project (non-recursive).
#
# Owns the board selection, the toolchains, the generic rules that turn the variables set by the
# fragments (*.mk, see docs/TEAM.md) into programs, and the top-level targets. Facts about a board
# live in boards/<board>/board.mk; what to build lives in the fragments.

BOARD ?= qemu-virt
BOARD_DIR := boards/$(BOARD)
ifeq ($(wildcard $(BOARD_DIR)/board.mk),)
  $(error Unknown BOARD '$(BOARD)'; known boards: $(notdir $(patsubst %/board.mk,%,$(wildcard boards/*/board.mk))))
endif
include $(BOARD_DIR)/board.mk

O         ?= build
BUILD     := $(O)/$(BOARD)
HOSTBUILD := $(O)/host
V         ?= 0
Q         := $(if $(filter 1,$(V)),,@)
say        = $(if $(filter 1,$(V)),,@printf '  %-7s %s\n' '$(1)' '$(2)';)

# --- toolchains --------------------------------------------------------------------------------
CROSS   ?= riscv64-unknown-elf-
CC      := $(CROSS)gcc
OBJCOPY := $(CROSS)objcopy
SIZE    := $(CROSS)size
NM      := $(CROSS)nm
HOSTCC  ?= cc
QEMU    ?= qemu-system-riscv32

# GCC 12 picks picolibc's multilib from -march; rv32imac_zicsr breaks that choice, so the ISA
# spec 2.2 (where zicsr is implied) is used instead (issue 2).
ARCH      := -march=$(BOARD_MARCH) -misa-spec=2.2 -mabi=$(BOARD_MABI)
WARN      := -Wall -Wextra -Werror -Wshadow -Wundef -Wstrict-prototypes -Wmissing-prototypes \
             -Wdouble-promotion
BOARD_DEFS = -DBOARD_NAME='"$(BOARD)"' -DBOARD_CLOCK_HZ=$(BOARD_CLOCK_HZ)u \
             -DBOARD_RAST_BASE=$(BOARD_RAST_BASE)u -DBOARD_UART_BASE=$(BOARD_UART_BASE)u \
             -DBOARD_UART_CLK=$(BOARD_UART_CLK)u -DBOARD_UART_IRQ=$(BOARD_UART_IRQ)u \
             -DBOARD_PLIC_BASE=$(BOARD_PLIC_BASE)u -DBOARD_FINISHER_BASE=$(BOARD_FINISHER_BASE)u \
             -DCONFIG_TRAP_EMU=$(CONFIG_TRAP_EMU)
TGT_CPPFLAGS = -I. $(BOARD_DEFS)
TGT_CFLAGS   = $(ARCH) --specs=picolibc.specs -std=gnu11 -O2 -g -ffunction-sections -fdata-sections -fno-common $(WARN)
TGT_LDFLAGS  = $(ARCH) --specs=picolibc.specs -DPICOLIBC_INTEGER_PRINTF_SCANF --oslib=$(BOARD_OSLIB) --crt0=hosted \
               -T$(BOARD_DIR)/memory.ld -Wl,--gc-sections
HOST_CPPFLAGS := -I.
HOST_CFLAGS   := -std=gnu11 -O2 -g -Wall -Wextra -Werror -Wshadow -Wundef
HOST_SAN      := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

# --- what the fragments fill in ----------------------------------------------------------------
FW_SRC       :=
HAL_SRC      :=
MODEL_SRC    :=
BOARD_RT_SRC :=
TARGET_TESTS :=
TARGET_PROGS :=
HOST_PROGS   :=
HOST_TESTS   :=
SCRIPT_TESTS :=
SCRIPT_TEST_DEPS :=
DEPS_PKGS    := make gcc libc6-dev gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf \
                qemu-system-misc openocd

# The firmware image; defined before the fragments because their rules name it.
FIRMWARE_ELF := $(BUILD)/firmware.elf

FRAGMENTS := $(sort $(wildcard hal/*.mk model/*.mk firmware/*.mk firmware/*/*.mk tests/*/*.mk \
                              host-tools/*/*.mk))
include $(FRAGMENTS)

# The board's own runtime (its board.mk's BOARD_SRC: board_init, and on qemu-virt the model) is
# part of every image, as the board's hardware is there whatever the image uses.
BOARD_RT_SRC += $(BOARD_SRC)
firmware_SRC := $(FW_SRC) $(BOARD_RT_SRC) $(HAL_SRC)

.DEFAULT_GOAL := all
.PHONY: all deps test test-host test-target check-nofloat run demo demo-boot clean distclean help \
        size

all: $(BUILD)/firmware.elf $(BUILD)/firmware.bin size

# Every .PHONY target of the Makefile and the fragments is listed here, except the internal
# ones that tests/foundation/test-scripts.sh names (it checks the list).
help:
	@echo "make [BOARD=$(BOARD)] [O=build] [V=1] TARGET"
	@echo "  all            firmware ELF, binary, map and size report for BOARD"
	@echo "  size           the firmware's size report"
	@echo "  demo           boot the firmware in QEMU, stream a mesh with tristream, write $(O)/demo/frame.png"
	@echo "  demo-boot      boot the firmware in QEMU and show it answering on its UART"
	@echo "  test           every host, target and script test; closes with 'N passed, N failed'"
	@echo "  test-host      the host tests only;  test-target: the QEMU target tests only"
	@echo "  check-nofloat  no float/double in the firmware and target test images"
	@echo "  run            boot the firmware in QEMU; its UART speaks the binary TRILINK link, so"
	@echo "                 use QEMU_SERIAL=tcp:127.0.0.1:PORT and tristream --port tcp:127.0.0.1:PORT"
	@echo "  bench          the shading bench under QEMU: $(O)/bench/results.csv, report.md, and"
	@echo "                 immediate against retained mode: retained.csv (2-3 min)"
	@echo "  bench-quick    a short bench run into $(O)/bench-quick;  bench-readme: copy its summary"
	@echo "  fuzz           run every fuzz harness (FUZZ_SECONDS each), keeping new inputs"
	@echo "  fuzz-cov       coverage of the fuzzed code;  fuzz-seeds: rewrite the link seeds"
	@echo "  soak-link      the link simulator's matrix at 10^7 frames per cell (nightly)"
	@echo "  link-cov       coverage report of firmware/link from its tests"
	@echo "  regs           regenerate hal/gen/rast_regs.h from the register map"
	@echo "  msgs           regenerate firmware/link/gen/msg_layout.h and firmware/link/PROTOCOL.md section 12"
	@echo "  rates          regenerate the line-rate tables of boards/*/README.md (host-tools/uartrates)"
	@echo "  flash          load, verify and start the firmware on a board through OpenOCD"
	@echo "  flash-spi      write firmware.bin to the board's SPI flash (persistent)"
	@echo "  bitstream      configure the FPGA with BITSTREAM=soc.bit (volatile)"
	@echo "  bitstream-spi  write BITSTREAM=soc.bit to the board's SPI flash"
	@echo "  deps           install the Debian packages the build needs"
	@echo "  clean          remove $(BUILD) and $(HOSTBUILD);  distclean: remove $(O)"
	@echo "known boards: $(notdir $(patsubst %/board.mk,%,$(wildcard boards/*/board.mk)))"

# --- Debian packages ---------------------------------------------------------------------------
# The stamp records the package list, so adding a package to a fragment re-runs the check.
DEPS_STAMP := $(O)/.deps-$(shell echo $(sort $(DEPS_PKGS)) | cksum | cut -d' ' -f1)
deps: $(DEPS_STAMP)
$(DEPS_STAMP):
	$(Q)host-tools/install-deps.sh $(sort $(DEPS_PKGS))
	$(Q)mkdir -p $(@D) && touch $@

# --- generic rules -----------------------------------------------------------------------------
# One object directory per program, so one source can be built with different flags.
# $(1) = program name, $(2) = output file, $(3) = object root, $(4) = compiler, $(5) = flags,
# $(6) = link flags.
define program
$(1)_OBJ := $$(patsubst %.c,$(3)/%.o,$$(filter %.c,$$($(1)_SRC))) \
            $$(patsubst %.S,$(3)/%.o,$$(filter %.S,$$($(1)_SRC)))
$(2): $$($(1)_OBJ) | $(DEPS_STAMP)
	$$(call say,LD,$$@)
	$(Q)mkdir -p $$(@D)
	$(Q)$(4) $$($(1)_OBJ) $(6) -o $$@
$(3)/%.o: %.c | $(DEPS_STAMP)
	$$(call say,CC,$$<)
	$(Q)mkdir -p $$(@D)
	$(Q)$(4) $(5) -MMD -MP -c $$< -o $$@
$(3)/%.o: %.S | $(DEPS_STAMP)
	$$(call say,AS,$$<)
	$(Q)mkdir -p $$(@D)
	$(Q)$(4) $(5) -MMD -MP -c $$< -o $$@
-include $$($(1)_OBJ:.o=.d)
endef

TGT_LINK = $(TGT_LDFLAGS) -Wl,-Map=$$@.map
$(eval $(call program,firmware,$(BUILD)/firmware.elf,$(BUILD)/obj/firmware,$(CC),\
  $(TGT_CPPFLAGS) $(TGT_CFLAGS) $$(firmware_CFLAGS),$(TGT_LINK)))

TARGET_ALL := $(TARGET_TESTS) $(TARGET_PROGS)
$(foreach t,$(TARGET_ALL),$(eval $(t)_SRC += $(BOARD_RT_SRC) $(HAL_SRC) tests/target/check.c))
$(foreach t,$(TARGET_ALL),$(eval $(call program,$(t),$(BUILD)/tests/$(t).elf,$(BUILD)/obj/$(t),\
  $(CC),$(TGT_CPPFLAGS) $(TGT_CFLAGS) $$($(t)_CFLAGS),$(TGT_LINK) $$($(t)_LDLIBS))))
$(foreach p,$(HOST_PROGS),$(eval $(call program,$(p),$(HOSTBUILD)/$(p),$(HOSTBUILD)/obj/$(p),\
  $(HOSTCC),$(HOST_CPPFLAGS) $(HOST_CFLAGS) $$($(p)_CFLAGS),$$($(p)_CFLAGS) $$($(p)_LDLIBS))))
$(foreach p,$(HOST_TESTS),$(eval $(call program,$(p),$(HOSTBUILD)/tests/$(p),\
  $(HOSTBUILD)/obj/tests/$(p),$(HOSTCC),$(HOST_CPPFLAGS) $(HOST_CFLAGS) $$($(p)_CFLAGS),\
  $$($(p)_CFLAGS) $$($(p)_LDLIBS))))

%.bin: %.elf
	$(call say,OBJCOPY,$@)
	$(Q)$(OBJCOPY) -O binary $< $@

size: $(BUILD)/firmware.elf
	$(Q)$(SIZE) $< | tee $(BUILD)/firmware.size

# --- tests -------------------------------------------------------------------------------------
TARGET_TEST_ELFS := $(TARGET_TESTS:%=$(BUILD)/tests/%.elf)
HOST_TEST_BINS   := $(HOST_TESTS:%=$(HOSTBUILD)/tests/%)
ALL_TARGET_ELFS   = $(FIRMWARE_ELF) $(TARGET_TEST_ELFS)
TEST_ENV = O=$(O) BUILD=$(BUILD) HOSTBUILD=$(HOSTBUILD) BOARD=$(BOARD) CROSS=$(CROSS) QEMU=$(QEMU) \
           NM=$(NM)

test: $(DEPS_STAMP) $(HOST_TEST_BINS) $(TARGET_TEST_ELFS) $(FIRMWARE_ELF) $(SCRIPT_TEST_DEPS)
	$(Q)$(TEST_ENV) tests/run-tests.sh $(addprefix host:,$(HOST_TEST_BINS)) \
	    $(addprefix target:,$(TARGET_TEST_ELFS)) $(addprefix script:,$(SCRIPT_TESTS))

test-host: $(DEPS_STAMP) $(HOST_TEST_BINS)
	$(Q)$(TEST_ENV) tests/run-tests.sh $(addprefix host:,$(HOST_TEST_BINS))

test-target: $(DEPS_STAMP) $(TARGET_TEST_ELFS)
	$(Q)$(TEST_ENV) tests/run-tests.sh $(addprefix target:,$(TARGET_TEST_ELFS))

check-nofloat: $(ALL_TARGET_ELFS)
	$(Q)$(TEST_ENV) tests/foundation/check-nofloat.sh $(ALL_TARGET_ELFS)

# --- running -----------------------------------------------------------------------------------
# On stdio the firmware's link (binary COBS frames: ANNOUNCE every 500 ms) goes to the
# terminal, so `run` says so and how to reach it with the host tool instead.
QEMU_SERIAL ?= stdio
run: $(BUILD)/firmware.elf
	$(Q)if [ "$(QEMU_SERIAL)" = stdio ]; then \
	    echo "make run: the firmware's UART speaks TRILINK, a binary protocol: what follows on"; \
	    echo "  this terminal is its frames (Ctrl-C quits). To talk to it, run"; \
	    echo "    make run QEMU_SERIAL=tcp:127.0.0.1:4444"; \
	    echo "  and in another terminal: build/host/tristream info --port tcp:127.0.0.1:4444"; \
	fi >&2
	$(Q)QEMU=$(QEMU) QEMU_SERIAL=$(QEMU_SERIAL) $(RUNNER) $< $(QEMU_ARGS)

# The main job belongs to the host tool's fragment (it sets DEMO_DEFINED); until it exists,
# the demo boots the firmware in QEMU and shows it answering on its UART.
ifeq ($(DEMO_DEFINED),)
demo: demo-boot
endif
demo-boot: $(BUILD)/tests/uart_echo.elf
	$(Q)QEMU=$(QEMU) tests/foundation/demo-boot.sh $<

clean:
	rm -rf $(BUILD) $(HOSTBUILD)
distclean:
	rm -rf $(O)
