# tests/faultproxy/faultproxy.mk: the fault-injecting TCP proxy (a host program), its unit and
# loopback tests, and the end-to-end render test through QEMU (tests/faultproxy/README.md).
HOST_PROGS += faultproxy
faultproxy_SRC    := tests/faultproxy/faultproxy.c tests/faultproxy/faults.c
faultproxy_LDLIBS := -lm

HOST_TESTS += test_faults
test_faults_SRC    := tests/faultproxy/test_faults.c tests/faultproxy/faults.c tests/target/check.c
test_faults_CFLAGS := $(HOST_SAN)
test_faults_LDLIBS := -lm

# The program itself between a loopback client and server (needs the binary: SCRIPT_TEST_DEPS
# makes `make test` build it first).
HOST_TESTS += test_proxy
test_proxy_SRC    := tests/faultproxy/test_proxy.c tests/target/check.c
test_proxy_CFLAGS := $(HOST_SAN)
SCRIPT_TEST_DEPS  += $(HOSTBUILD)/faultproxy

# End to end: QEMU + firmware, tristream on a clean link and through the proxy (skipped, and
# not counted as passed, while `tristream render --port tcp:` cannot render at all).
SCRIPT_TESTS     += tests/faultproxy/e2e.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tristream $(BUILD)/firmware.elf
