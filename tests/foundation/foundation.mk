# tests/foundation/foundation.mk: tests of the build, the board runtime and the HAL basics.
TARGET_TESTS += test_trap_emu test_instret
TARGET_PROGS += uart_echo fault_report
test_trap_emu_SRC := tests/foundation/test_trap_emu.c
test_instret_SRC  := tests/foundation/test_instret.c
uart_echo_SRC     := tests/foundation/uart_echo.c
fault_report_SRC  := tests/foundation/fault_report.c

HOST_TESTS += test_hal_host
test_hal_host_SRC    := tests/foundation/test_hal_host.c tests/target/check.c hal/mmio.c \
                        hal/host/timer_host.c
test_hal_host_CFLAGS := -DHAL_MMIO_MODEL $(HOST_SAN)

SCRIPT_TESTS += tests/foundation/check-nofloat.sh tests/foundation/test-scripts.sh \
                tests/foundation/check-citations.sh
SCRIPT_TEST_DEPS += $(BUILD)/tests/test_instret.elf $(BUILD)/tests/uart_echo.elf \
                    $(BUILD)/tests/fault_report.elf
