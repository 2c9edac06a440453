# tests/tristream/tristream.mk - tests of the host tool: the scene path (host test, ASan/UBSan),
# the command line's bad-input behaviour against misbehaving fake devices (run.sh), and the
# real link against the firmware in QEMU over TCP, a pty and `--port qemu` (qemu.sh); depth at a
# crease (crease.sh); the link under load, stalls, drops and dead ends (link.sh); every mesh of assimp-testmodels, adaptive against phong (meshes.sh).
HOST_TESTS += test_tristream_scene
# The light rule (firmware/app/scene.c) is checked against the kernels' and the reference's.
test_tristream_scene_SRC    = tests/tristream/test_scene.c $(TRISTREAM_SCENE_SRC) tests/target/check.c \
                              firmware/app/scene.c firmware/shade/state.c firmware/shade/brdf.c \
                              firmware/fixed/fxmath.c firmware/fixed/tables.c $(REF_SRC)
test_tristream_scene_CFLAGS = $(HOST_SAN)
test_tristream_scene_LDLIBS = -lassimp $(REF_LDLIBS)

HOST_PROGS += fakedev
fakedev_SRC := tests/tristream/fakedev.c $(APP_SRC) $(APP_HOST_DEPS_SRC) tests/link/frame_sim.c $(LINK_SRC)

# The link's name tables in firmware/link/README.md, from firmware/link/wire.h and msg.h.
HOST_PROGS += linknames
linknames_SRC := tests/tristream/linknames.c firmware/link/wire.c firmware/link/msg.c firmware/link/msg_mesh.c \
                 firmware/link/crc32c.c firmware/link/cobs.c
SCRIPT_TESTS     += tests/tristream/names-check.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/linknames

SCRIPT_TESTS     += tests/tristream/run.sh tests/tristream/qemu.sh tests/tristream/crease.sh \
                    tests/tristream/meshes.sh tests/tristream/link.sh tests/tristream/readback.sh
DEPS_PKGS        += valgrind
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tristream $(HOSTBUILD)/fakedev $(FIRMWARE_ELF)
