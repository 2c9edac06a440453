/*
 * tests/faultproxy/faults.c - the seeded fault model (see faults.h).
 */
#include "tests/faultproxy/faults.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* xorshift64* (Vigna): small, fast, and good enough to place faults. */
static uint64_t
rnd(struct fault_chan *c)
{
    c->rng ^= c->rng >> 12;
    c->rng ^= c->rng << 25;
    c->rng ^= c->rng >> 27;
    return c->rng * 0x2545F4914F6CDD1DULL;
}

/* Uniform in [0, 1). */
static double
unit(struct fault_chan *c)
{
    return (double)(rnd(c) >> 11) * (1.0 / 9007199254740992.0);
}

static int
chance(struct fault_chan *c, double p)
{
    return p > 0.0 && unit(c) < p;
}

/* Bits before the next flip: geometric with success probability ber (inversion method). */
static uint64_t
gap(struct fault_chan *c)
{
    double u, g;

    if (c->cfg.ber <= 0.0) {
        return UINT64_MAX;
    }
    if (c->cfg.ber >= 1.0) {
        return 0;
    }
    u = 1.0 - unit(c); /* (0, 1] */
    g = floor(log(u) / log1p(-c->cfg.ber));
    return g >= 1.8e19 ? UINT64_MAX : (uint64_t)g;
}

void
fault_init(struct fault_chan *c, const struct fault_cfg *cfg, uint64_t seed, unsigned dir)
{
    memset(c, 0, sizeof(*c));
    c->cfg = *cfg;
    if (c->cfg.burst_max < 1) {
        c->cfg.burst_max = 1;
    }
    if (c->cfg.stall_ms < 1) {
        c->cfg.stall_ms = 1;
    }
    /* splitmix64 of (seed, dir): distinct, never-zero xorshift states. */
    c->rng = seed + 0x9E3779B97F4A7C15ULL * (dir + 1u);
    c->rng = (c->rng ^ (c->rng >> 30)) * 0xBF58476D1CE4E5B9ULL;
    c->rng = (c->rng ^ (c->rng >> 27)) * 0x94D049BB133111EBULL;
    c->rng ^= c->rng >> 31;
    if (c->rng == 0) {
        c->rng = 1;
    }
    c->next_flip = gap(c);
}

size_t
fault_apply(struct fault_chan *c, const uint8_t *in, size_t n, uint8_t *out)
{
    size_t o = 0;

    for (size_t i = 0; i < n; i++) {
        uint8_t b = in[i];

        c->st.bytes_in++;
        if (chance(c, c->cfg.drop)) {
            c->st.drops++;
            continue;
        }
        /* Flips: consume this byte's 8 bits from the gap counter. */
        for (unsigned left = 8; left > 0;) {
            if (c->next_flip >= left) {
                if (c->next_flip != UINT64_MAX) {
                    c->next_flip -= left;
                }
                break;
            }
            left -= (unsigned)c->next_flip + 1u;
            b ^= (uint8_t)(1u << left);
            c->st.bit_flips++;
            c->next_flip = gap(c);
        }
        if (c->burst_left == 0 && chance(c, c->cfg.burst)) {
            c->burst_left = 1u + (unsigned)(rnd(c) % c->cfg.burst_max);
            c->st.bursts++;
        }
        if (c->burst_left > 0) {
            b = (uint8_t)rnd(c);
            c->burst_left--;
            c->st.burst_bytes++;
        }
        out[o++] = b;
        if (chance(c, c->cfg.insert)) {
            out[o++] = (uint8_t)rnd(c);
            c->st.inserts++;
        }
    }
    c->st.bytes_out += o;
    return o;
}

unsigned
fault_stall(struct fault_chan *c)
{
    if (!chance(c, c->cfg.stall)) {
        return 0;
    }
    c->st.stalls++;
    return 1u + (unsigned)(rnd(c) % c->cfg.stall_ms);
}

int
fault_parse(struct fault_cfg *cfg, const char *spec, char *err, size_t errlen)
{
    char buf[512], *save = NULL;

    if (strlen(spec) >= sizeof(buf)) {
        snprintf(err, errlen, "fault spec too long");
        return -1;
    }
    strcpy(buf, spec);
    for (char *tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '='), *end;
        double v;

        if (eq == NULL) {
            snprintf(err, errlen, "'%s': expected name=value", tok);
            return -1;
        }
        *eq = '\0';
        v = strtod(eq + 1, &end);
        if (end == eq + 1 || *end != '\0' || !(v >= 0.0) || v > 1e9) {
            snprintf(err, errlen, "'%s': bad value '%s'", tok, eq + 1);
            return -1;
        }
        if ((strcmp(tok, "ber") == 0 || strcmp(tok, "drop") == 0 || strcmp(tok, "insert") == 0 ||
             strcmp(tok, "burst") == 0 || strcmp(tok, "stall") == 0) && v > 1.0) {
            snprintf(err, errlen, "'%s': a probability must be in [0, 1]", tok);
            return -1;
        }
        if (strcmp(tok, "ber") == 0) {
            cfg->ber = v;
        } else if (strcmp(tok, "drop") == 0) {
            cfg->drop = v;
        } else if (strcmp(tok, "insert") == 0) {
            cfg->insert = v;
        } else if (strcmp(tok, "burst") == 0) {
            cfg->burst = v;
        } else if (strcmp(tok, "burst_max") == 0 && v >= 1 && v <= 4096) {
            cfg->burst_max = (unsigned)v;
        } else if (strcmp(tok, "stall") == 0) {
            cfg->stall = v;
        } else if (strcmp(tok, "stall_ms") == 0 && v >= 1 && v <= 60000) {
            cfg->stall_ms = (unsigned)v;
        } else {
            snprintf(err, errlen, "unknown fault '%s' or value out of range", tok);
            return -1;
        }
    }
    return 0;
}
