# tests/shade/slerp.mk: slerp and bisection against the renormalized-lerp reference on the long
# spans of H8 and across the terminator (H17), and the recurrence alone against exact slerp.
HOST_TESTS += test_shade_slerp
test_shade_slerp_SRC    := tests/shade/test_slerp.c tests/target/check.c $(SHADE_TEST_KERNEL_SRC)
test_shade_slerp_CFLAGS := $(HOST_SAN)
test_shade_slerp_LDLIBS := -lm
