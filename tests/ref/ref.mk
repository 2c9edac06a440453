# tests/ref/ref.mk - host tests of the reference renderer, the metrics and PNG I/O.
HOST_TESTS += test_ref
test_ref_SRC        = tests/ref/test_ref.c tests/target/check.c $(REF_SRC)
test_ref_CFLAGS     = $(HOST_SAN)
test_ref_LDLIBS     = $(REF_LDLIBS)
HOST_TESTS += test_metrics
test_metrics_SRC    = tests/ref/test_metrics.c tests/target/check.c $(REF_SRC)
test_metrics_CFLAGS = $(HOST_SAN)
test_metrics_LDLIBS = $(REF_LDLIBS)
