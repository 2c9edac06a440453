# tests/vertex/vertex.mk: the vertex stage (firmware/vertex) against a double transform of the
# same integer meshes on the host (real meshes through assimp, hard cases, bad input, retained
# against the host tool's immediate projection), through the frame renderer (retained frames
# against immediate ones), and its rv32 build under QEMU, which measures instructions a vertex
# and a culled back face and gives the same records as the host (crc-match.sh).
HOST_TESTS += test_vertex
test_vertex_SRC    = tests/vertex/test_vertex.c tests/vertex/vref.c $(VERTEX_SRC) \
                     firmware/fixed/fxmath.c firmware/fixed/tables.c \
                     $(TRISTREAM_SCENE_SRC) tests/target/check.c
test_vertex_CFLAGS = $(HOST_SAN)
test_vertex_LDLIBS = -lassimp -lm
DEPS_PKGS += libassimp-dev assimp-testmodels

# host and rv32 bit-identical: the same integer scenes on both sides (crc-match.sh)
VERTEX_SCENE_SRC := tests/vertex/scenes.c $(VERTEX_SRC) firmware/fixed/fxmath.c \
                    firmware/fixed/tables.c
HOST_PROGS += vertex_crc_host
vertex_crc_host_SRC := tests/vertex/crc_host.c $(VERTEX_SCENE_SRC)
TARGET_TESTS += test_vertex_target
test_vertex_target_SRC := tests/vertex/test_target.c $(VERTEX_SCENE_SRC)
SCRIPT_TESTS += tests/vertex/crc-match.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/vertex_crc_host $(BUILD)/tests/test_vertex_target.elf

# the stage's records through the unchanged frame renderer (frame_draw, the shading kernels,
# setup and the rasterizer model behind the MMIO seam): retained against immediate frames
HOST_TESTS += test_vertex_frame
test_vertex_frame_SRC    = tests/vertex/test_frame.c tests/vertex/vref.c $(VERTEX_SRC) \
                           $(FRAME_SRC) firmware/app/scene.c $(SHADE_SRC) $(RAST_HOST_SRC) \
                           hal/mmio.c hal/host/timer_host.c firmware/link/crc32c.c \
                           $(TRISTREAM_SCENE_SRC) tests/target/check.c
test_vertex_frame_CFLAGS = $(RAST_HOST_CFLAGS) $(HOST_SAN)
test_vertex_frame_LDLIBS = -lassimp -lm
