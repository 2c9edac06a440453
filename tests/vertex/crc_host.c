/*
 * tests/vertex/crc_host.c - prints the vertex stage's record CRCs of tests/vertex/scenes.c on
 * the host, for crc-match.sh to compare with the rv32 build (test_vertex_target).
 */
#include "tests/vertex/scenes.h"

static struct vx_vert slots[VS_SLOTS];

int
main(void)
{
    return vs_print_crcs(slots) != 0;
}
