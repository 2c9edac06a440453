/*
 * tests/link/sim_tri.h - the channel simulator's triangle source and oracle hash, shared by
 * the simulated host (which sends the triangles) and the simulated rasterizer
 * (tests/link/frame_sim.c, which hashes what it was asked to draw).
 *
 * The hash (FNV-1a 64 over the decoded fields, not the wire bytes) is independent of the
 * link's CRC-32C, so a corruption that slips past the link shows up here.
 */
#ifndef TESTS_LINK_SIM_TRI_H
#define TESTS_LINK_SIM_TRI_H

#include <stdint.h>

#include "firmware/link/msg.h"

#define SIM_FNV_INIT 0xCBF29CE484222325ull

static inline uint64_t
sim_fnv(uint64_t h, uint32_t v)
{
    for (int i = 0; i < 4; i++) {
        h ^= (uint8_t)(v >> (8 * i));
        h *= 0x100000001B3ull;
    }
    return h;
}

static inline uint64_t
sim_tri_hash(uint64_t h, const struct msg_tri *t)
{
    h = sim_fnv(h, t->format);
    for (int k = 0; k < 3; k++) {
        h = sim_fnv(h, (uint32_t)(uint16_t)t->v[k].x | ((uint32_t)(uint16_t)t->v[k].y << 16));
        h = sim_fnv(h, t->v[k].z);
        if (t->format == MSG_TRI_FMT_LIT) {
            h = sim_fnv(h, (uint32_t)(uint16_t)t->v[k].n[0] |
                               ((uint32_t)(uint16_t)t->v[k].n[1] << 16));
            h = sim_fnv(h, (uint16_t)t->v[k].n[2]);
        } else {
            h = sim_fnv(h, t->v[k].rgb[0] | (t->v[k].rgb[1] << 8) | (t->v[k].rgb[2] << 16));
        }
    }
    return sim_fnv(h, t->material);
}

/* The fake framebuffer the simulated rasterizer "draws": the stream hash and the count,
 * little-endian, so FRAME_RESULT.fb_crc certifies exactly which triangles were drawn. */
#define SIM_FB_W 4u
#define SIM_FB_H 1u
#define SIM_FB_BPP 4u

#endif /* TESTS_LINK_SIM_TRI_H */
