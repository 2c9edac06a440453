# tests/shade/highlight.mk: highlight-preserving Gouraud on edge peaks (H15) end to end through
# the rasterizer model on the host: peak loss, coverage, seam, H14/H15 (test_highlight.c).
HOST_TESTS += test_shade_highlight
test_shade_highlight_SRC    := tests/shade/test_highlight.c $(SHADE_SRC) $(RAST_TEST_HOST_SRC)
test_shade_highlight_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN)
test_shade_highlight_LDLIBS := -lm
