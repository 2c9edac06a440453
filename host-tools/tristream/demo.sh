#!/usr/bin/env bash
# host-tools/tristream/demo.sh - the body of `make demo` (host-tools/tristream/tristream.mk):
# boots the firmware in QEMU, streams a real mesh with the adaptive method (--immediate), reads
# the frame back and writes $DEMO_DIR/frame.png, ref.png (the double reference) and diff.png,
# then prints tristream's summary: triangles/s, CPU instructions per frame and per pixel,
# rasterizer cycles and the error against the reference. Then retained mode (TRILINK v1.1
# MESH): `tristream spin` uploads the same mesh once and draws it turning, one DRAW a frame,
# and prints frames/s at the boards' clocks (from the device's cycles) and on the wall.
#
# Environment (from make): HOSTBUILD, DEMO_DIR, FIRMWARE_ELF (empty while the firmware has no
# sources: the demo then says so and renders with --model, the same firmware code on the host).
set -eu
TS=$HOSTBUILD/tristream
mkdir -p "$DEMO_DIR"

# A real mesh from Debian's assimp-testmodels (a bison, 3732 triangles, smooth normals), else a
# generated sphere.
MESH=/usr/share/assimp/models/OBJ/WusonOBJ.obj
VIEW="--rotate 0,150,0"
if [ ! -f "$MESH" ]; then
    echo "demo: assimp-testmodels is not installed; using a generated sphere"
    MESH=sphere:48
    VIEW=
fi
OUT="--out $DEMO_DIR/frame.png --ref $DEMO_DIR/ref.png --diff $DEMO_DIR/diff.png"

if [ -n "${FIRMWARE_ELF:-}" ] && [ -f "$FIRMWARE_ELF" ]; then
    echo "demo: booting $FIRMWARE_ELF in QEMU (qemu-system-riscv32 virt, -icount shift=0) and"
    echo "      streaming $MESH with the adaptive method over its UART (TCP chardev)"
    # shellcheck disable=SC2086
    "$TS" render "$MESH" $VIEW --port qemu --firmware "$FIRMWARE_ELF" --shading adaptive \
        --immediate $OUT
    echo "demo: retained mode: the mesh uploaded once, then one 86-byte DRAW a frame"
    "$TS" spin "$MESH" --port qemu --firmware "$FIRMWARE_ELF" --shading adaptive --frames 6 \
        --step 60
else
    echo "demo: NOTE - the firmware image does not exist yet (the firmware app has no sources),"
    echo "      so QEMU cannot be booted; rendering with --model instead: the firmware's frame"
    echo "      renderer, shading kernels and the rasterizer model compiled for the host."
    # shellcheck disable=SC2086
    "$TS" render "$MESH" $VIEW --model --shading adaptive --immediate $OUT
    "$TS" spin "$MESH" --model --shading adaptive --frames 6 --step 60
fi
echo "demo: wrote $DEMO_DIR/frame.png, $DEMO_DIR/ref.png and $DEMO_DIR/diff.png"
