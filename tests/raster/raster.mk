# tests/raster/raster.mk: tests of the rasterizer (register map, model, driver, setup), on the
# host (model behind the MMIO seam) and on qemu-virt (trap-and-emulate).
RAST_TEST_HOST_SRC := tests/raster/rtest.c tests/target/check.c $(RAST_HOST_SRC) hal/mmio.c \
                      hal/host/timer_host.c firmware/link/crc32c.c
RAST_TEST_HOST_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN)

HOST_TESTS += test_rast_coverage test_rast_modes test_rast_driver test_rast_regs test_rast_mesh
test_rast_coverage_SRC    := tests/raster/test_coverage.c $(RAST_TEST_HOST_SRC)
test_rast_coverage_CFLAGS := $(RAST_TEST_HOST_CFLAGS)
test_rast_coverage_LDLIBS := -lm
test_rast_modes_SRC       := tests/raster/test_modes.c $(RAST_TEST_HOST_SRC)
test_rast_modes_CFLAGS    := $(RAST_TEST_HOST_CFLAGS)
test_rast_driver_SRC      := tests/raster/test_driver.c $(filter-out model/rast_host.c,$(RAST_TEST_HOST_SRC))
test_rast_driver_CFLAGS   := $(RAST_TEST_HOST_CFLAGS)
test_rast_regs_SRC        := tests/raster/test_regs.c $(RAST_TEST_HOST_SRC)
test_rast_regs_CFLAGS     := $(RAST_TEST_HOST_CFLAGS)
test_rast_mesh_SRC        := tests/raster/test_mesh.c $(RAST_TEST_HOST_SRC)
test_rast_mesh_CFLAGS     := $(RAST_TEST_HOST_CFLAGS)
test_rast_mesh_LDLIBS     := -lassimp -lm
DEPS_PKGS += libassimp-dev assimp-testmodels

# The same fixed scene, its CRC printed by both; regs-check diffs the generated files.
HOST_PROGS += rast_scene_host
rast_scene_host_SRC    := tests/raster/scene_main.c $(RAST_TEST_HOST_SRC)
rast_scene_host_CFLAGS := $(RAST_HOST_CFLAGS)

# The device (on qemu-virt the model) comes with the board's runtime (BOARD_SRC).
RAST_TEST_TGT_SRC := tests/raster/rtest.c firmware/setup/setup.c firmware/link/crc32c.c
TARGET_TESTS += test_rast_target
test_rast_target_SRC := tests/raster/test_target.c $(RAST_TEST_TGT_SRC)

SCRIPT_TESTS += tests/raster/regs-check.sh tests/raster/crc-match.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/regmap $(HOSTBUILD)/rast_scene_host $(BUILD)/tests/test_rast_target.elf

HOST_TESTS += test_rast_setup_unit
test_rast_setup_unit_SRC    := tests/raster/test_setup_unit.c $(RAST_TEST_HOST_SRC)
test_rast_setup_unit_CFLAGS := $(RAST_TEST_HOST_CFLAGS)

HOST_TESTS += test_rast_zpixels
test_rast_zpixels_SRC    := tests/raster/test_zpixels.c $(RAST_TEST_HOST_SRC)
test_rast_zpixels_CFLAGS := $(RAST_TEST_HOST_CFLAGS)

# setup's 32-bit fast paths against its 64-bit reference paths (same program, two builds).
HOST_PROGS += rast_setup_dump rast_setup_dump_wide
rast_setup_dump_SRC         := tests/raster/setup_dump.c $(RAST_TEST_HOST_SRC)
rast_setup_dump_CFLAGS      := $(RAST_HOST_CFLAGS)
rast_setup_dump_wide_SRC    := tests/raster/setup_dump.c $(RAST_TEST_HOST_SRC)
rast_setup_dump_wide_CFLAGS := $(RAST_HOST_CFLAGS) -DSETUP_WIDE_ONLY
SCRIPT_TESTS += tests/raster/setup32.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/rast_setup_dump $(HOSTBUILD)/rast_setup_dump_wide
