# tests/faultproxy/faultproxy.mk: the fault-injecting TCP proxy (a host program), its unit and
# loopback tests, and the end-to-end render test through QEMU (tests/faultproxy/README.md).
HOST_PROGS += faultproxy
faultproxy_SRC    := tests/faultproxy/faultproxy.c tests/faultproxy/faults.c
faultproxy_LDLIBS := -lm

HOST_TESTS += test_faults
test_faults_SRC    := tests/faultproxy/test_faults.c tests/faultproxy/faults.c
test_faults_CFLAGS := $(HOST_SAN)
test_faults_LDLIBS := -lm
