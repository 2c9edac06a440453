# firmware/vertex/vertex.mk: the vertex stage (firmware/vertex/README.md). VERTEX_SRC is what a
# program needs besides firmware/fixed (in SHADE_SRC for the firmware).
VERTEX_SRC := $(addprefix firmware/vertex/,clz.c prepare.c transform.c project.c clip.c \
              cache.c draw.c)
FW_SRC += $(VERTEX_SRC)
