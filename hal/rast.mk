# hal/rast.mk: the rasterizer's driver, DMA pool, model, setup and register-map generator.
#
# Host programs that want the rasterizer (e.g. `tristream render --model`) link
#   $(RAST_HOST_SRC) hal/mmio.c hal/host/timer_host.c   with   $(RAST_HOST_CFLAGS)
# (see tests/model/README.md).
HAL_SRC   += hal/rast.c hal/dma.c
FW_SRC    += firmware/setup/setup.c
MODEL_SRC += tests/model/rast_model.c tests/model/rast_draw.c tests/model/rast_tri.c \
             tests/model/rast_emu.c

RAST_MODEL_CORE  := tests/model/rast_model.c tests/model/rast_draw.c tests/model/rast_tri.c
RAST_HOST_SRC    := hal/rast.c hal/dma.c firmware/setup/setup.c $(RAST_MODEL_CORE) \
                    tests/model/rast_host.c
RAST_HOST_CFLAGS := -DHAL_MMIO_MODEL

# The register map generator (hal/rast_regs.def -> hal/gen/rast_regs.h, README table).
HOST_PROGS += regmap
regmap_SRC := host-tools/regmap/regmap.c

.PHONY: regs
regs: $(HOSTBUILD)/regmap
	$(HOSTBUILD)/regmap header > hal/gen/rast_regs.h
	HOSTBUILD=$(HOSTBUILD) tests/raster/regs-check.sh --update
