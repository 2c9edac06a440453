# firmware/app/app.mk: the firmware application (command handler, scene, frames) and main.
# APP_SRC is the device's command handler without rendering (tests/link's simulator links it
# with its own frame double); FRAME_SRC renders on the rasterizer (firmware, or the host with
# $(RAST_HOST_SRC) and $(SHADE_SRC): `tristream render --model`). The retained meshes
# (RETAINED_SRC, in APP_SRC) need the vertex stage: a host program that links APP_SRC without
# SHADE_SRC adds $(APP_HOST_DEPS_SRC) (the vertex stage, firmware/fixed and the host timer).
RETAINED_SRC := firmware/app/retained.c firmware/app/mesh_store.c firmware/app/draw.c
APP_SRC   := firmware/app/app.c firmware/app/scene.c firmware/app/readback.c $(RETAINED_SRC)
FRAME_SRC := firmware/app/frame.c
FW_SRC    += $(APP_SRC) $(FRAME_SRC) firmware/main.c
APP_HOST_DEPS_SRC = $(VERTEX_SRC) firmware/fixed/fxmath.c firmware/fixed/tables.c \
                    hal/host/timer_host.c

# The retained-mesh arena per board (firmware/app/retained.h), below each board's RAM
# (boards/*/memory.ld) with the framebuffer, z buffer (2 x 1.2 MB) and the 2 MiB vertex cache.
MESH_ARENA_BYTES_qemu-virt := 16777216
MESH_ARENA_BYTES_arty-a7   := 33554432
MESH_ARENA_BYTES_ulx3s     := 8388608
TGT_CPPFLAGS += -DMESH_ARENA_BYTES=$(MESH_ARENA_BYTES_$(BOARD))u
