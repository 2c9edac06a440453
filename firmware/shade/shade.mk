# firmware/shade/shade.mk: the fixed-point library and the shading kernels (linked into the
# firmware; the host's `render --model` path links $(SHADE_SRC) as well).
# SHADE_KERNEL_SRC: the BRDFs and span kernels, without setup (the host's span tests link these);
# SHADE_TRI_SRC: the per-triangle methods over setup and shade_triangle's dispatch (tri.c).
SHADE_KERNEL_SRC := firmware/fixed/fxmath.c firmware/fixed/tables.c \
                    firmware/shade/names.c firmware/shade/state.c firmware/shade/brdf.c \
                    firmware/shade/eval.c firmware/shade/gouraud_sw.c firmware/shade/phong.c \
                    firmware/shade/duff.c firmware/shade/slerp.c firmware/shade/segments.c \
                    firmware/shade/bisection.c firmware/shade/cone.c
SHADE_TRI_SRC := firmware/shade/tri_job.c firmware/shade/light_cache.c firmware/shade/spans.c firmware/shade/duff_tri.c \
                 firmware/shade/bishop_weimer.c firmware/shade/highlight.c \
                 firmware/shade/plan_table.c firmware/shade/plan_pass.c \
                 firmware/shade/plan_few.c firmware/shade/plan_split.c firmware/shade/plan.c \
                 firmware/shade/tri.c
SHADE_SRC := $(SHADE_KERNEL_SRC) $(SHADE_TRI_SRC)
FW_SRC += $(SHADE_SRC)
