# tests/link/link.mk: unit tests of the link, the seeded channel simulator (matrix in make test,
# a larger soak in `make soak-link`), and the firmware boot test under QEMU.
SIM_SRC := tests/link/sim.c tests/link/frame_sim.c $(APP_SRC) $(APP_HOST_DEPS_SRC) $(LINK_SRC) \
           hal/uart_rates.c \
           tests/target/check.c
# CRC-32C by the SSE4.2 instruction on x86-64 hosts (firmware/link/crc32c.c; the simulator
# checks it against the bitwise form at start-up): the table was a third of its time.
SIM_CFLAGS := $(if $(filter x86_64,$(shell uname -m)),-msse4.2)

HOST_TESTS += test_link_framing
test_link_framing_SRC    := tests/link/test_framing.c tests/target/check.c $(LINK_SRC)
test_link_framing_CFLAGS := $(HOST_SAN)

# The offsets header and the tables of firmware/link/PROTOCOL.md match firmware/link/msg_layout.def.
SCRIPT_TESTS     += tests/link/msgs-check.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/msgmap

HOST_TESTS += test_link_endpoint
test_link_endpoint_SRC    := tests/link/test_endpoint.c tests/link/frame_sim.c $(APP_SRC) $(APP_HOST_DEPS_SRC) \
                             $(LINK_SRC) tests/target/check.c
test_link_endpoint_CFLAGS := $(HOST_SAN)

# The acceptance matrix (S0-S5, S9 of firmware/link/PROTOCOL.md) at 10^6 frames per cell
# (~46 s of CPU, > 10^4 resets); the same code under ASan+UBSan at 10^5 (~15 s); the positive
# control with an 8-bit sum as check.
HOST_TESTS += test_link_sim test_link_sim_asan test_link_sim_weak
test_link_sim_SRC         := $(SIM_SRC)
test_link_sim_CFLAGS      := -DSIM_DEFAULT_MATRIX=1000000 $(SIM_CFLAGS)
test_link_sim_LDLIBS      := -lm
test_link_sim_asan_SRC    := $(SIM_SRC)
test_link_sim_asan_CFLAGS := -DSIM_DEFAULT_MATRIX=100000 $(HOST_SAN) $(SIM_CFLAGS)
test_link_sim_asan_LDLIBS := -lm
test_link_sim_weak_SRC    := $(SIM_SRC)
test_link_sim_weak_CFLAGS := -DSIM_DEFAULT_MATRIX=100000 -DLINK_WEAK_CHECK=8 $(SIM_CFLAGS)
test_link_sim_weak_LDLIBS := -lm

# The seeded failures found at 10^6 frames per cell, replayed from their seeds (tests/link/sim.c
# regress(): S1 BER 1e-3 seed 13, a frame > 3 s; S9 seed 60, a reset needing 4 HELLO attempts).
HOST_TESTS += test_link_sim_regress
test_link_sim_regress_SRC    := $(SIM_SRC)
test_link_sim_regress_CFLAGS := -DSIM_DEFAULT_REGRESS=1 $(SIM_CFLAGS)
test_link_sim_regress_LDLIBS := -lm

# The simulator as a tool: `build/host/sim --help`-style options at the top of tests/link/sim.c.
HOST_PROGS += sim sim_crc16
sim_SRC          := $(SIM_SRC)
sim_CFLAGS       := $(SIM_CFLAGS)
sim_LDLIBS       := -lm
sim_crc16_SRC    := $(SIM_SRC)
sim_crc16_CFLAGS := -DLINK_WEAK_CHECK=16 $(SIM_CFLAGS)
sim_crc16_LDLIBS := -lm

# The nightly soak: the matrix at 10^7 frames per cell, and the CRC-16/CCITT positive control
# over 10^7 frames at BER 1e-3 (firmware/link/PROTOCOL.md 11: 16 undetected per 10^7 with CRC-16;
# CRC-32C must stay at 0). SOAK_FRAMES=1000000 for the make-test size.
SOAK_FRAMES ?= 10000000
.PHONY: soak-link
soak-link: $(HOSTBUILD)/sim $(HOSTBUILD)/sim_crc16
	$(HOSTBUILD)/sim --matrix --frames $(SOAK_FRAMES)
	$(HOSTBUILD)/sim_crc16 --matrix --frames 10000000

# The firmware under QEMU: boots, announces, handshakes, renders a frame equal to the host
# model's and reads it back (tests/link/fw_talk.c over the UART's TCP chardev).
HOST_PROGS += fw_talk
fw_talk_SRC    := tests/link/fw_talk.c $(LINK_SRC) firmware/app/scene.c $(FRAME_SRC) \
                  $(SHADE_SRC) $(RAST_HOST_SRC) hal/mmio.c hal/host/timer_host.c \
                  tests/target/check.c
fw_talk_CFLAGS := $(RAST_HOST_CFLAGS)
SCRIPT_TESTS     += tests/link/qemu.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/fw_talk $(BUILD)/firmware.elf
# Three boots, three boot ids (the RTC under -icount; tests/link/boot_id.sh).
SCRIPT_TESTS     += tests/link/boot_id.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tristream

# Coverage of the framing and link code (firmware/link/*.c): the unit tests, a short matrix of
# the simulator and the link fuzz harnesses' corpora (tests/fuzz), built with clang's source
# coverage, merged into one llvm-cov report (tests/link/coverage.sh; also $(O)/link-cov/).
LINK_COV_PROGS := test_link_framing test_link_endpoint sim
define link_cov_prog
$(HOSTBUILD)/cov/$(1): $$($(1)_SRC) | $(DEPS_STAMP)
	$$(call say,COVCC,$$@)
	$(Q)mkdir -p $$(@D)
	$(Q)$(FUZZ_CC) $(FUZZ_COV_CFLAGS) $$($(1)_SRC) $$($(1)_LDLIBS) -o $$@
endef
$(foreach p,$(LINK_COV_PROGS),$(eval $(call link_cov_prog,$(p))))
LINK_COV_FUZZ := link_rx dev_cmds host_replies
.PHONY: link-cov
link-cov: $(LINK_COV_PROGS:%=$(HOSTBUILD)/cov/%) $(LINK_COV_FUZZ:%=$(HOSTBUILD)/fuzz/cov_%)
	$(Q)HOSTBUILD=$(HOSTBUILD) O=$(O) LINK_COV_PROGS="$(LINK_COV_PROGS)" \
	    LINK_COV_FUZZ="$(LINK_COV_FUZZ)" tests/link/coverage.sh

# The UART receive interrupt's cost in instructions (per interrupt, per byte) under QEMU, for
# the line-rate budget of boards/arty-a7/README.md (tests/link/uart_isr.c).
TARGET_TESTS += test_uart_isr
test_uart_isr_SRC := tests/link/uart_isr.c

# The switch end to end over a pty against QEMU, and against a device without it
# (tests/link/baud.sh).
SCRIPT_TESTS     += tests/link/baud.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tristream $(HOSTBUILD)/fakedev $(BUILD)/firmware.elf

# The switch's pieces, deterministic: divisors, payloads, the device's rules, the host's
# sequence (tests/link/test_baud.c).
HOST_TESTS += test_baud
test_baud_SRC    := tests/link/test_baud.c tests/link/frame_sim.c $(APP_SRC) $(APP_HOST_DEPS_SRC) \
                    $(LINK_SRC) hal/uart_rates.c tests/target/check.c
test_baud_CFLAGS := $(HOST_SAN)
test_baud_LDLIBS := -lm

# An idle firmware sleeps in wfi and leaves the host's CPU alone; its timers still fire
# (tests/link/idle-cpu.sh, a CPU-time bound).
SCRIPT_TESTS     += tests/link/idle-cpu.sh
SCRIPT_TEST_DEPS += $(BUILD)/firmware.elf

# The READBACK_RLE pixel code: round trips, hard images, bad streams (tests/link/test_rle.c).
HOST_TESTS += test_rle
test_rle_SRC    := tests/link/test_rle.c firmware/link/rle.c tests/target/check.c
test_rle_CFLAGS := $(HOST_SAN)

# READBACK_RLE end to end in memory: the device's handler on the rasterizer model, a host
# endpoint and tristream's rlerx; resets and losses mid-readback, bad requests and answers.
HOST_TESTS += test_readback
test_readback_SRC    := tests/link/test_readback.c $(APP_SRC) $(VERTEX_SRC) $(LINK_SRC) $(FRAME_SRC) \
                        $(SHADE_SRC) $(RAST_HOST_SRC) hal/mmio.c hal/host/timer_host.c \
                        host-tools/tristream/rlerx.c tests/target/check.c
test_readback_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN)

# The pixel code on rv32: its cost per pixel (bounded) and the target's decoder.
TARGET_TESTS += test_rle_target
test_rle_target_SRC := tests/link/test_rle_target.c firmware/link/rle.c firmware/link/crc32c.c
