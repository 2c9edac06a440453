# tests/shade/shade.mk: accuracy tests of firmware/fixed and firmware/shade against double math
# (host), end to end through the rasterizer model (host), and the rv32 build under QEMU.
SHADE_TEST_KERNEL_SRC := $(SHADE_KERNEL_SRC)

HOST_TESTS += test_shade_fixed test_shade_brdf test_shade_span test_shade_tri
test_shade_fixed_SRC    := tests/shade/test_fixed.c tests/target/check.c firmware/fixed/fxmath.c \
                           firmware/fixed/tables.c
test_shade_fixed_CFLAGS := $(HOST_SAN)
test_shade_fixed_LDLIBS := -lm
test_shade_brdf_SRC     := tests/shade/test_brdf.c tests/target/check.c $(SHADE_TEST_KERNEL_SRC)
test_shade_brdf_CFLAGS  := $(HOST_SAN)
test_shade_brdf_LDLIBS  := -lm
test_shade_span_SRC     := tests/shade/test_span.c tests/target/check.c $(SHADE_TEST_KERNEL_SRC)
test_shade_span_CFLAGS  := $(HOST_SAN)
test_shade_span_LDLIBS  := -lm
test_shade_tri_SRC      := tests/shade/test_tri.c $(SHADE_SRC) $(RAST_TEST_HOST_SRC)
test_shade_tri_CFLAGS   := $(RAST_HOST_CFLAGS) $(HOST_SAN)
test_shade_tri_LDLIBS   := -lm
HOST_TESTS += test_light_cache
test_light_cache_SRC    := tests/shade/test_light_cache.c $(SHADE_SRC) $(RAST_TEST_HOST_SRC)
test_light_cache_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN)

# the two random end-to-end tests on seeds 1..4 (tests/shade/seeds.sh; the 50-seed sweep:
# `tests/shade/seeds.sh 0 50`)
SCRIPT_TESTS += tests/shade/seeds.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tests/test_shade_tri $(HOSTBUILD)/tests/test_shade_highlight

# host and rv32 bit-identical: the same vectors on both sides, compared by crc-match.sh
# (spans through every kernel x BRDF, and triangles through shade_triangle and the model)
SHADE_VEC_SRC := tests/shade/vectors.c tests/shade/vectors_tri.c $(SHADE_SRC)
HOST_PROGS += shade_vectors_host
shade_vectors_host_SRC := $(sort tests/shade/vectors_host.c $(SHADE_VEC_SRC) $(RAST_TEST_HOST_SRC))
shade_vectors_host_CFLAGS := $(RAST_HOST_CFLAGS)
TARGET_TESTS += test_shade_target
test_shade_target_SRC := $(sort tests/shade/test_target.c $(SHADE_VEC_SRC) $(RAST_TEST_TGT_SRC))
SCRIPT_TESTS += tests/shade/crc-match.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/shade_vectors_host $(BUILD)/tests/test_shade_target.elf
