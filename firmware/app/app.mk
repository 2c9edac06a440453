# firmware/app/app.mk: the firmware application (command handler, scene, frames) and main.
# APP_SRC is the device's command handler without rendering (tests/link's simulator links it
# with its own frame double); FRAME_SRC renders on the rasterizer (firmware, or the host with
# $(RAST_HOST_SRC) and $(SHADE_SRC): `tristream render --model`).
APP_SRC   := firmware/app/app.c firmware/app/scene.c firmware/app/readback.c
FRAME_SRC := firmware/app/frame.c
FW_SRC    += $(APP_SRC) $(FRAME_SRC) firmware/main.c
