# tests/raster/raster.mk: tests of the rasterizer (register map, model, driver, setup), on the
# host (model behind the MMIO seam) and on qemu-virt (trap-and-emulate).
RAST_TEST_HOST_SRC := tests/raster/rtest.c tests/target/check.c $(RAST_HOST_SRC) hal/mmio.c \
                      hal/host/timer_host.c firmware/link/crc32c.c
RAST_TEST_HOST_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN)

HOST_TESTS += test_rast_coverage test_rast_modes
test_rast_coverage_SRC    := tests/raster/test_coverage.c $(RAST_TEST_HOST_SRC)
test_rast_coverage_CFLAGS := $(RAST_TEST_HOST_CFLAGS)
test_rast_coverage_LDLIBS := -lm
test_rast_modes_SRC       := tests/raster/test_modes.c $(RAST_TEST_HOST_SRC)
test_rast_modes_CFLAGS    := $(RAST_TEST_HOST_CFLAGS)
