# host-tools/tristream/tristream.mk - the host tool `tristream`, its tests' programs and
# `make demo` (docs/DESIGN.md section 10; host-tools/tristream/README.md).
#
# tristream links the shared sans-IO link (firmware/link), the reference renderer
# (host-tools/ref) and, for `render --model`, the firmware's frame renderer, shading kernels and
# setup with the rasterizer model behind the MMIO seam (RAST_HOST_SRC, -DHAL_MMIO_MODEL).

TRISTREAM_DIR  := host-tools/tristream
# The scene path (no link, no device): also what tests/tristream/test_scene links.
TRISTREAM_SCENE_SRC := $(addprefix $(TRISTREAM_DIR)/,tool.c mesh.c shapes.c screen.c view.c \
                       trifile.c quant.c text.c palette.c)
TRISTREAM_SRC  := $(TRISTREAM_SCENE_SRC) $(addprefix $(TRISTREAM_DIR)/,main.c port.c ports.c \
                  session.c stream.c progress.c fb.c devmodel.c \
                  serial_rate.c rlerx.c rmesh.c retained.c spin.c)
TRISTREAM_LINK_SRC   = $(wildcard firmware/link/*.c)
TRISTREAM_MODEL_SRC  = $(FRAME_SRC) firmware/app/scene.c firmware/app/readback.c \
                       firmware/app/draw.c $(VERTEX_SRC) $(SHADE_SRC) $(RAST_HOST_SRC) hal/mmio.c \
                       hal/host/timer_host.c
TRISTREAM_LDLIBS     = -lassimp -lserialport $(REF_LDLIBS) -lm

HOST_PROGS += tristream
tristream_SRC    = $(TRISTREAM_SRC) $(REF_SRC) $(TRISTREAM_LINK_SRC) $(TRISTREAM_MODEL_SRC)
tristream_CFLAGS = $(RAST_HOST_CFLAGS)
tristream_LDLIBS = $(TRISTREAM_LDLIBS)

DEPS_PKGS += libassimp-dev libserialport-dev libpng-dev assimp-testmodels

# --- make demo -----------------------------------------------------------------------------
DEMO_DEFINED := 1
DEMO_DIR     := $(O)/demo
.PHONY: demo
demo: $(DEPS_STAMP) $(HOSTBUILD)/tristream $(FIRMWARE_ELF)
	$(Q)HOSTBUILD=$(HOSTBUILD) BUILD=$(BUILD) DEMO_DIR=$(DEMO_DIR) FIRMWARE_ELF=$(FIRMWARE_ELF) \
	    $(TRISTREAM_DIR)/demo.sh
