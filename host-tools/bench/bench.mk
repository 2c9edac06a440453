# host-tools/bench/bench.mk - `make bench` and `make bench-quick` (docs/DESIGN.md 8 and 10).
#
# The host program build/host/bench writes scene blobs and turns the firmware's results into
# the reports; the firmware image $(BUILD)/tests/bench_fw.elf (tests/bench/bench.mk) renders
# them under QEMU; host-tools/bench/run.sh drives the two. Outputs: $(O)/bench/results.csv,
# report.md, stability.md, stability.csv, pareto.png, and from tristream and the firmware
# ($(FIRMWARE_ELF) in QEMU): link.csv/.md (link.sh) and retained.csv/.md (retained.sh)
# (bench-quick: $(O)/bench-quick/, the shading part only).
HOST_PROGS += bench
bench_SRC = host-tools/bench/main.c host-tools/bench/eval.c host-tools/bench/scenes.c \
            host-tools/bench/report.c firmware/shade/names.c \
            host-tools/tristream/mesh.c host-tools/tristream/shapes.c \
            host-tools/tristream/view.c host-tools/tristream/screen.c \
            host-tools/tristream/quant.c host-tools/tristream/tool.c $(REF_SRC)
bench_LDLIBS = -lassimp $(REF_LDLIBS)
DEPS_PKGS += libassimp-dev assimp-testmodels gnuplot-nox

BENCH_ENV = BENCH=$(HOSTBUILD)/bench FW=$(BUILD)/tests/bench_fw.elf RUNNER=$(RUNNER) QEMU=$(QEMU) \
            TRISTREAM=$(HOSTBUILD)/tristream FIRMWARE=$(FIRMWARE_ELF) \
            VERTEX_FW=$(BUILD)/tests/test_vertex_target.elf

.PHONY: bench bench-quick bench-check-ready bench-readme
bench: bench-check-ready $(DEPS_STAMP) $(HOSTBUILD)/bench $(BUILD)/tests/bench_fw.elf \
       $(HOSTBUILD)/tristream $(FIRMWARE_ELF) $(BUILD)/tests/test_vertex_target.elf
	$(Q)$(BENCH_ENV) host-tools/bench/run.sh full $(O)/bench

bench-quick: bench-check-ready $(DEPS_STAMP) $(HOSTBUILD)/bench $(BUILD)/tests/bench_fw.elf
	$(Q)$(BENCH_ENV) host-tools/bench/run.sh quick $(O)/bench-quick

# The README's summary table and plot, from the last `make bench` (tracked files: commit them).
bench-readme:
	$(Q)host-tools/bench/update-readme.sh $(O)/bench/summary.md host-tools/bench/README.md
	$(Q)cp $(O)/bench/pareto.png host-tools/bench/pareto.png

# BENCH_FW_READY is set by tests/bench/bench.mk once the kernels are part of FW_SRC.
bench-check-ready:
	$(Q)test -n "$(BENCH_FW_READY)" || { echo "bench: firmware/shade is not in FW_SRC yet:" \
	    "no bench firmware to run" >&2; exit 1; }
