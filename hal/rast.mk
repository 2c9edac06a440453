# hal/rast.mk: the rasterizer's driver, DMA pool, setup and register-map generator. The model
# that stands in for the device on qemu-virt and on the host is model/ (model/model.mk).
HAL_SRC   += hal/rast.c hal/dma.c
FW_SRC    += firmware/setup/setup.c

# The register map generator (hal/rast_regs.def -> hal/gen/rast_regs.h, README table).
HOST_PROGS += regmap
regmap_SRC := host-tools/regmap/regmap.c

.PHONY: regs
regs: $(HOSTBUILD)/regmap
	$(HOSTBUILD)/regmap header > hal/gen/rast_regs.h
	HOSTBUILD=$(HOSTBUILD) tests/raster/regs-check.sh --update
