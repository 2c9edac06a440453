# tests/mesh/mesh.mk: the retained meshes (issue 15): the protocol end to end on the host
# (firmware/app/retained.c, mesh_store.c, draw.c over tests/link/frame_sim.c).
HOST_TESTS += test_mesh_link
test_mesh_link_SRC    = tests/mesh/test_mesh_link.c tests/link/frame_sim.c $(APP_SRC) \
                        $(APP_HOST_DEPS_SRC) $(LINK_SRC) tests/target/check.c
test_mesh_link_CFLAGS = $(HOST_SAN)
