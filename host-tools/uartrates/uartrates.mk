# host-tools/uartrates/uartrates.mk: the per-board line-rate tables (boards/*/README.md) from
# hal/uart_rates.c; tests/link/rates-check.sh fails when one is stale, `make rates` rewrites them.
HOST_PROGS += uartrates
uartrates_SRC := host-tools/uartrates/uartrates.c hal/uart_rates.c

SCRIPT_TESTS     += tests/link/rates-check.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/uartrates

.PHONY: rates
rates: $(HOSTBUILD)/uartrates
	HOSTBUILD=$(HOSTBUILD) tests/link/rates-check.sh --update
