# tests/mesh/mesh.mk: the retained meshes (issue 15): the protocol end to end on the host
# (firmware/app/retained.c, mesh_store.c, draw.c over tests/link/frame_sim.c).
HOST_TESTS += test_mesh_link
test_mesh_link_SRC    = tests/mesh/test_mesh_link.c tests/link/frame_sim.c $(APP_SRC) \
                        $(APP_HOST_DEPS_SRC) $(LINK_SRC) tests/target/check.c
test_mesh_link_CFLAGS = $(HOST_SAN)

# retained frames against immediate frames of the same view (the host tool's paths, the model)
HOST_TESTS += test_retained_frame
test_retained_frame_SRC    = tests/mesh/test_retained_frame.c $(filter-out %/main.c,$(TRISTREAM_SRC)) \
                             $(REF_SRC) $(TRISTREAM_LINK_SRC) $(TRISTREAM_MODEL_SRC) \
                             tests/target/check.c
test_retained_frame_CFLAGS = $(RAST_HOST_CFLAGS)
test_retained_frame_LDLIBS = $(TRISTREAM_LDLIBS)

# against the firmware in QEMU: CRCs equal the model's, link bytes a frame, resume, resets
SCRIPT_TESTS     += tests/mesh/retained.sh
SCRIPT_TEST_DEPS += $(HOSTBUILD)/tristream $(FIRMWARE_ELF)
