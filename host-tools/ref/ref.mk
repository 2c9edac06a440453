# host-tools/ref/ref.mk - the double-precision reference renderer, metrics and PNG I/O.
#
# A library of sources, not a program: host programs that render references or compute errors
# add $(REF_SRC) to their _SRC and $(REF_LDLIBS) to their _LDLIBS (see host-tools/ref/README.md).
REF_SRC    := host-tools/ref/ref.c host-tools/ref/metrics.c host-tools/ref/png_io.c
REF_LDLIBS := -lpng -lm
DEPS_PKGS  += libpng-dev
