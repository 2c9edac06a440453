# model/model.mk: the rasterizer's bit-exact C model (model/README.md).
#
# MODEL_SRC is the model alone: qemu-virt's board runtime links it (boards/qemu-virt/board.mk,
# reached by trap-and-emulate), and so do the fuzzers and host tests. Host programs that want the
# whole rasterizer (e.g. `tristream render --model`) link
#   $(RAST_HOST_SRC) hal/mmio.c hal/host/timer_host.c   with   $(RAST_HOST_CFLAGS)
# i.e. the driver, setup and the model behind the MMIO seam (model/rast_host.c).
MODEL_SRC += model/rast_model.c model/rast_draw.c model/rast_tri.c model/rast_setup.c

RAST_HOST_SRC    := hal/rast.c hal/dma.c firmware/setup/setup.c $(MODEL_SRC) model/rast_host.c
RAST_HOST_CFLAGS := -DHAL_MMIO_MODEL
