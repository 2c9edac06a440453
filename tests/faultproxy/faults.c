/*
 * tests/faultproxy/faults.c - the seeded fault model (see faults.h).
 */
#include "tests/faultproxy/faults.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int
chance(struct fault_chan *c, double p)
{
    return p > 0.0 && rng_unit(&c->rng) < p;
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
    u = 1.0 - rng_unit(&c->rng); /* (0, 1] */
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
    /* One stream per (seed, dir): distinct for every seed below 2^63. */
    rng_seed(&c->rng, seed * 2u + (dir & 1u));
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
            c->burst_left = 1u + (unsigned)(rng_next(&c->rng) % c->cfg.burst_max);
            c->st.bursts++;
        }
        if (c->burst_left > 0) {
            b = (uint8_t)rng_next(&c->rng);
            c->burst_left--;
            c->st.burst_bytes++;
        }
        out[o++] = b;
        if (chance(c, c->cfg.insert)) {
            out[o++] = (uint8_t)rng_next(&c->rng);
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
    return 1u + (unsigned)(rng_next(&c->rng) % c->cfg.stall_ms);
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
