# tests/fuzz/fuzz.mk: libFuzzer harnesses (clang, ASan/UBSan), their plain replay tests, the
# bounded fuzz run of `make test`, the long `make fuzz` and the `make fuzz-cov` coverage report.
# See tests/fuzz/README.md.
#
# Each harness h is one source tests/fuzz/fz_<h>.c with LLVMFuzzerTestOneInput, built twice:
#   $(HOSTBUILD)/fuzz/fz_<h>         clang -fsanitize=fuzzer,address,undefined (the fuzzer)
#   $(HOSTBUILD)/tests/fuzz_replay_<h>  cc + ASan/UBSan + tests/fuzz/replay.c: replays
#                                    tests/fuzz/corpus/<h> and tests/fuzz/regress/<h>
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 600
FUZZ_CFLAGS  := -std=gnu11 -g -O1 -I. -Wall -Wextra -Werror -Wshadow -Wundef \
                -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
                -fno-omit-frame-pointer -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
FUZZ_COV_CFLAGS := -std=gnu11 -g -O0 -I. -fprofile-instr-generate -fcoverage-mapping

FUZZ_LINK_SRC := $(sort $(wildcard firmware/link/*.c))
FUZZ_COMMON   := tests/fuzz/lib_util.c

FUZZ_SCRIPT   := tests/fuzz/lib_script.c tests/fuzz/lib_msg.c
# The plain driver that replays a harness's corpus and regressions (with the check convention).
FUZZ_REPLAY_SRC := tests/fuzz/replay.c tests/target/check.c

FUZZ_HARNESSES := link_rx dev_cmds host_replies model_ring trifile mesh

fz_link_rx_SRC      := tests/fuzz/fz_link_rx.c $(FUZZ_COMMON) $(FUZZ_LINK_SRC)
# The firmware application with its real renderer on the rasterizer model (host MMIO seam).
fz_dev_cmds_SRC     := tests/fuzz/fz_dev_cmds.c $(FUZZ_SCRIPT) $(FUZZ_COMMON) $(FUZZ_LINK_SRC) \
                       $(APP_SRC) $(VERTEX_SRC) $(FRAME_SRC) $(SHADE_SRC) $(RAST_HOST_SRC) hal/mmio.c \
                       hal/host/timer_host.c
fz_dev_cmds_CFLAGS  := $(RAST_HOST_CFLAGS)
fz_host_replies_SRC := tests/fuzz/fz_host_replies.c $(FUZZ_SCRIPT) $(FUZZ_COMMON) $(FUZZ_LINK_SRC)
# The rasterizer model alone (model/), with the host DMA pool and timer it links against.
fz_model_ring_SRC    := tests/fuzz/fz_model_ring.c $(FUZZ_COMMON) $(FUZZ_LINK_SRC) \
                        $(MODEL_SRC) \
                        hal/dma.c hal/host/timer_host.c
fz_model_ring_CFLAGS := -DHAL_MMIO_MODEL
# tristream's loaders, with the few modules they call (listed here: host-tools/*.mk fragments
# are read after this one).
fz_trifile_SRC    := tests/fuzz/fz_trifile.c tests/fuzz/lib_file.c $(FUZZ_COMMON) $(FUZZ_LINK_SRC) \
                     host-tools/tristream/trifile.c host-tools/tristream/screen.c \
                     host-tools/tristream/text.c \
                     host-tools/tristream/tool.c
fz_trifile_LDLIBS := -lm
fz_mesh_SRC       := tests/fuzz/fz_mesh.c tests/fuzz/lib_file.c $(FUZZ_COMMON) $(FUZZ_LINK_SRC) \
                     host-tools/tristream/mesh.c host-tools/tristream/shapes.c \
                     host-tools/tristream/tool.c
fz_mesh_LDLIBS    := -lassimp -lm

# --- the fuzzers -----------------------------------------------------------------------------
FUZZ_BINS := $(FUZZ_HARNESSES:%=$(HOSTBUILD)/fuzz/fz_%)
define fuzz_harness
$(HOSTBUILD)/fuzz/fz_$(1): $$(fz_$(1)_SRC) | $(DEPS_STAMP)
	$$(call say,FUZZCC,$$@)
	$(Q)mkdir -p $$(@D)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $$(fz_$(1)_CFLAGS) -MMD -MP -MF $$@.d $$(fz_$(1)_SRC) \
	    $$(fz_$(1)_LDLIBS) -o $$@
-include $(HOSTBUILD)/fuzz/fz_$(1).d

$(HOSTBUILD)/fuzz/cov_$(1): $$(fz_$(1)_SRC) $(FUZZ_REPLAY_SRC) | $(DEPS_STAMP)
	$$(call say,COVCC,$$@)
	$(Q)mkdir -p $$(@D)
	$(Q)$(FUZZ_CC) $(FUZZ_COV_CFLAGS) $$(fz_$(1)_CFLAGS) $$(fz_$(1)_SRC) $(FUZZ_REPLAY_SRC) \
	    $$(fz_$(1)_LDLIBS) -o $$@

HOST_TESTS += fuzz_replay_$(1)
fuzz_replay_$(1)_SRC    := $$(fz_$(1)_SRC) $(FUZZ_REPLAY_SRC)
fuzz_replay_$(1)_CFLAGS := $(HOST_SAN) $$(fz_$(1)_CFLAGS) \
    -DFUZZ_REPLAY_DIRS='"tests/fuzz/corpus/$(1) tests/fuzz/regress/$(1)"'
fuzz_replay_$(1)_LDLIBS := $$(fz_$(1)_LDLIBS)
endef
$(foreach h,$(FUZZ_HARNESSES),$(eval $(call fuzz_harness,$(h))))

# --- make test: every harness for FUZZ_TEST_SECONDS on the committed corpus ------------------
SCRIPT_TESTS     += tests/fuzz/run-fuzz.sh
SCRIPT_TEST_DEPS += $(FUZZ_BINS)
DEPS_PKGS        += clang libclang-rt-14-dev llvm

.PHONY: fuzz fuzz-cov fuzz-bins
fuzz-bins: $(FUZZ_BINS)

# The long run: new inputs are kept in $(O)/fuzz/corpus/<h> between runs (README: merging them
# into the committed corpus).
fuzz: $(FUZZ_BINS)
	$(Q)HOSTBUILD=$(HOSTBUILD) O=$(O) FUZZ_TEST_SECONDS=$(FUZZ_SECONDS) FUZZ_KEEP=1 \
	    FUZZ_HARNESSES="$(FUZZ_HARNESSES)" tests/fuzz/run-fuzz.sh

# Line/branch coverage of the harnessed code over the committed corpus (+ $(O)/fuzz/corpus).
fuzz-cov: $(FUZZ_HARNESSES:%=$(HOSTBUILD)/fuzz/cov_%)
	$(Q)HOSTBUILD=$(HOSTBUILD) O=$(O) FUZZ_HARNESSES="$(FUZZ_HARNESSES)" tests/fuzz/coverage.sh

# The link harnesses' seeds are written by a program with the real encoders (checked in).
HOST_PROGS += fuzz_mkseeds
fuzz_mkseeds_SRC := tests/fuzz/mkseeds.c $(FUZZ_LINK_SRC) $(RAST_HOST_SRC) hal/mmio.c \
                    hal/host/timer_host.c
fuzz_mkseeds_CFLAGS := $(RAST_HOST_CFLAGS)
.PHONY: fuzz-seeds
fuzz-seeds: $(HOSTBUILD)/fuzz_mkseeds
	$(Q)$< tests/fuzz/corpus
