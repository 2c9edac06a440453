# tests/shade/plan.mk: the adaptive method (firmware/shade/plan.c) end to end on the host:
# watertight subdivision, the per-piece bound against the double reference, hard-case choices.
HOST_TESTS += test_shade_plan
test_shade_plan_SRC    := tests/shade/test_plan.c $(SHADE_SRC) $(RAST_TEST_HOST_SRC)
test_shade_plan_CFLAGS := $(RAST_HOST_CFLAGS) $(HOST_SAN) -DPLAN_BIG_AREA=64
test_shade_plan_LDLIBS := -lm
# PLAN_BIG_AREA=64: from 64 px the test's triangles are estimated as the firmware's large ones
# (at their darkest vertex: most of them are subdivided), so the split paths are what it checks.
