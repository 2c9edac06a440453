/*
 * model/rast_tri.c: the model's TRI command: validation (guard band), clipping, and the
 * three traversal modes with their cycle costs.
 *
 *   serial   one unit walks each row's covered run, 1 px/clk.
 *   even/odd one unit, two interpolators per run: the even stream is seeded with V, the odd one
 *            with V + DX, both step by 2 DX (docs/METHODS.md §3): 2 px/clk.
 *   Sierp.   four units, one per midline sub-triangle (docs/METHODS.md §2). Each unit has
 *            its own edge constants (the parent edges and the midlines, in doubled units) and
 *            seeds its interpolators from the plane at its own start pixel; the triangle takes
 *            as long as its slowest unit. Where it is valid (even edge vectors, unclipped) the
 *            paper's replay runs instead: T1 walked, T2/T3 translated, T4 reflected.
 *
 * Every pixel value is S + DX*(x - x0) + DY*(y - y0) modulo 2^32 however it is reached (DDA
 * steps, even/odd streams or per-unit seeds), so all modes give the same framebuffer, bit for
 * bit; the tests check it. Cycle model of one unit: per row of its box, max(1, ceil(n / P))
 * cycles for a covered run of n pixels at P px/clk (an edge walker finds the run ends while the
 * previous row is written, so a row costs at least its one walker step). A TRI costs the command
 * fetch (RAST_CYC_CMD_BASE + 31/4 words) plus its slowest unit.
 */
#include <stddef.h>

#include "hal/bits.h"
#include "hal/gen/rast_regs.h"
#include "hal/rast_cmd.h"
#include "model/rast_draw.h"

/* The parent triangle as decoded from the command. */
struct tri {
    int32_t a[3], b[3];
    int64_t c[3];          /* unbiased, at (bx0, by0) */
    int32_t bias[3];
    int bx0, by0, bx1, by1;
    uint32_t s[RAST_ATTRS];
    uint32_t dx[RAST_ATTRS], dy[RAST_ATTRS];
    int32_t vx[3], vy[3];  /* Q12.4 */
};

/* One traversal unit: three edge functions over a box (already clipped). */
struct unit {
    int64_t a[3], b[3];
    int64_t c[3];          /* biased, at (x0, y0): covered iff >= 0 */
    int64_t br[3];         /* added to c for the dual (bottom-right) mask of the replay */
    int x0, y0, x1, y1;
};

static int64_t
edge_at(const struct tri *t, int k, int x, int y)
{
    return t->c[k] + (int64_t)t->a[k] * (x - t->bx0) + (int64_t)t->b[k] * (y - t->by0);
}

static uint32_t
plane_at(const struct tri *t, int attr, int x, int y)
{
    return t->s[attr] + t->dx[attr] * (uint32_t)(x - t->bx0) + t->dy[attr] * (uint32_t)(y - t->by0);
}

static void
emit(struct rast_draw *d, int x, int y, const uint32_t *v)
{
    rast_draw_pixel(d, x, y, v);
}

/* Down one pixel row, as both traversals step: the edge functions by their y coefficient, the
 * attributes by their y step. */
static void
next_row(const struct tri *t, const struct unit *u, int64_t er[3], uint32_t vr[RAST_ATTRS])
{
    for (int k = 0; k < 3; k++) {
        er[k] += u->b[k];
    }
    for (int a = 0; a < RAST_ATTRS; a++) {
        vr[a] += t->dy[a];
    }
}

/* Walks one unit at ppc (1 or 2) pixels per clock; returns its cycles, counts its pixels. */
static uint32_t
walk(struct rast_draw *d, const struct tri *t, const struct unit *u, unsigned ppc, uint32_t *npix)
{
    uint32_t cycles = 0;
    int64_t er[3];
    uint32_t vr[RAST_ATTRS];

    *npix = 0;
    if (u->x0 >= u->x1 || u->y0 >= u->y1) {
        return 0;
    }
    for (int k = 0; k < 3; k++) {
        er[k] = u->c[k];
    }
    for (int a = 0; a < RAST_ATTRS; a++) {
        vr[a] = plane_at(t, a, u->x0, u->y0);
    }
    for (int y = u->y0; y < u->y1; y++) {
        int64_t e[3] = {er[0], er[1], er[2]};
        int xa = u->x1, xb = u->x0;
        uint32_t v[RAST_ATTRS], vo[RAST_ATTRS];
        int n;

        /* The run of covered centres (an intersection of half-planes: contiguous). */
        for (int x = u->x0; x < u->x1; x++) {
            if (e[0] >= 0 && e[1] >= 0 && e[2] >= 0) {
                xa = imin(xa, x);
                xb = x + 1;
            }
            for (int k = 0; k < 3; k++) {
                e[k] += u->a[k];
            }
        }
        n = xb > xa ? xb - xa : 0;
        cycles += n == 0 ? 1u : ((uint32_t)n + ppc - 1) / ppc;
        *npix += (uint32_t)n;
        for (int a = 0; a < RAST_ATTRS; a++) {
            v[a] = vr[a] + t->dx[a] * (uint32_t)(xa - u->x0);
            vo[a] = v[a] + t->dx[a];
        }
        if (ppc == 1) {
            for (int x = xa; x < xb; x++) {
                emit(d, x, y, v);
                for (int a = 0; a < RAST_ATTRS; a++) {
                    v[a] += t->dx[a];
                }
            }
        } else {
            /* Even stream at xa, xa+2, ..., odd stream at xa+1, ...: both step by 2 DX. */
            for (int x = xa; x < xb; x += 2) {
                emit(d, x, y, v);
                if (x + 1 < xb) {
                    emit(d, x + 1, y, vo);
                }
                for (int a = 0; a < RAST_ATTRS; a++) {
                    v[a] += t->dx[a] << 1;
                    vo[a] += t->dx[a] << 1;
                }
            }
        }
        next_row(t, u, er, vr);
    }
    return cycles;
}

/* Pixel range [*i0, *i1) whose centres lie in [lo, hi], coordinates in 1/32 px. */
static void
centre_range(int32_t lo, int32_t hi, int *i0, int *i1)
{
    /* centre of pixel i is 32 i + 16: i0 = ceil((lo - 16) / 32), i1 = floor((hi - 16) / 32) + 1 */
    *i0 = (int)((lo - 16 + 31) >> 5);
    *i1 = (int)((hi - 16) >> 5) + 1;
}

/* Box of the triangle with doubled vertices p[3] (1/32 px), clipped to the parent's box. */
static void
unit_box(struct unit *u, const int32_t px[3], const int32_t py[3], const struct unit *clip)
{
    int32_t xmin = imin(px[0], imin(px[1], px[2])), xmax = imax(px[0], imax(px[1], px[2]));
    int32_t ymin = imin(py[0], imin(py[1], py[2])), ymax = imax(py[0], imax(py[1], py[2]));

    centre_range(xmin, xmax, &u->x0, &u->x1);
    centre_range(ymin, ymax, &u->y0, &u->y1);
    u->x0 = imax(u->x0, clip->x0);
    u->x1 = imin(u->x1, clip->x1);
    u->y0 = imax(u->y0, clip->y0);
    u->y1 = imin(u->y1, clip->y1);
}

/*
 * The four Sierpinski units. With E0 + E1 + E2 = D > 0 everywhere, the midline parallel to
 * edge k is 2 E_k = D. Corner unit k (at the vertex opposite edge k) covers 2 E_k - D + bias_k
 * >= 0 and the two other parent edges; the centre unit covers D - 2 E_k - 1 - bias_k >= 0 for
 * all k, the exact complement on each midline. So a centre on a midline goes to the corner unit
 * iff the parent edge is top-left (same orientation), otherwise to the centre unit (reversed
 * orientation): the four units partition the parent's pixels exactly (tests check it).
 */
static void
sierp_units(const struct tri *t, int64_t dd, const struct unit *clip, struct unit u[4])
{
    int32_t mx[3], my[3]; /* doubled midpoints of edge k: v_k + v_(k+1) */

    for (int k = 0; k < 3; k++) {
        mx[k] = t->vx[k] + t->vx[(k + 1) % 3];
        my[k] = t->vy[k] + t->vy[(k + 1) % 3];
    }
    for (int k = 0; k < 3; k++) {
        int o = (k + 2) % 3; /* the vertex opposite edge k */
        int32_t px[3] = {2 * t->vx[o], mx[(k + 1) % 3], mx[(k + 2) % 3]};
        int32_t py[3] = {2 * t->vy[o], my[(k + 1) % 3], my[(k + 2) % 3]};

        unit_box(&u[k], px, py, clip);
    }
    unit_box(&u[3], mx, my, clip);
    for (int k = 0; k < 3; k++) {
        for (int j = 0; j < 3; j++) {
            int64_t ej = edge_at(t, j, u[k].x0, u[k].y0);

            u[k].a[j] = 2 * (int64_t)t->a[j];
            u[k].b[j] = 2 * (int64_t)t->b[j];
            u[k].c[j] = j == k ? 2 * ej - dd + t->bias[j] : 2 * ej + 2 * t->bias[j];
            /* The dual mask: w > 0, or w == 0 on a non-top-left edge (in doubled units). */
            u[k].br[j] = j == k ? -1 - 2 * t->bias[j] : -1 - 4 * t->bias[j];
        }
    }
    for (int j = 0; j < 3; j++) {
        int64_t ej = edge_at(t, j, u[3].x0, u[3].y0);

        u[3].a[j] = -2 * (int64_t)t->a[j];
        u[3].b[j] = -2 * (int64_t)t->b[j];
        u[3].c[j] = dd - 2 * ej - 1 - t->bias[j];
    }
}

/*
 * The replay of the paper (docs/METHODS.md §2), valid only when it maps pixel centres onto pixel
 * centres: both edge vectors from v0 even in pixels (multiples of 32 subpixels), the
 * reflection centre c = v0 + (v1 + v2) / 2 on the pixel-corner lattice (v0 a multiple of 8
 * subpixels), and nothing clipped (the replayed pixels must land inside the clip rectangle).
 */
static int
replay_valid(const struct tri *t, const struct unit *clip)
{
    int32_t ux = t->vx[1] - t->vx[0], uy = t->vy[1] - t->vy[0];
    int32_t wx = t->vx[2] - t->vx[0], wy = t->vy[2] - t->vy[0];
    int32_t px[3] = {2 * t->vx[0], 2 * t->vx[1], 2 * t->vx[2]};
    int32_t py[3] = {2 * t->vy[0], 2 * t->vy[1], 2 * t->vy[2]};
    struct unit full;
    struct unit huge = {
        .x0 = -RAST_GUARD_PX, .y0 = -RAST_GUARD_PX, .x1 = RAST_GUARD_PX, .y1 = RAST_GUARD_PX,
    };

    if (((ux | uy | wx | wy) & 31) != 0 || ((t->vx[0] | t->vy[0]) & 7) != 0) {
        return 0;
    }
    unit_box(&full, px, py, &huge);
    return full.x0 >= clip->x0 && full.x1 <= clip->x1 && full.y0 >= clip->y0 && full.y1 <= clip->y1;
}

/*
 * Walks T1 (the unit at v0) only. Its top-left mask, translated by (v1 - v0) / 2 and
 * (v2 - v0) / 2, gives T2 and T3; its dual mask, reflected through c, gives T4, whose values
 * are K - V (V affine, so V(c - p) = K - V(p) modulo 2^32). All four run in lockstep: a row
 * costs max(1, the longer of the two runs).
 */
static uint32_t
replay(struct rast_draw *d, const struct tri *t, const struct unit *u, uint32_t npix[4])
{
    int tx[2] = {(t->vx[1] - t->vx[0]) / 32, (t->vx[2] - t->vx[0]) / 32};
    int ty[2] = {(t->vy[1] - t->vy[0]) / 32, (t->vy[2] - t->vy[0]) / 32};
    /* pixel index of the reflection: q = (cx - 1) - p with cx = c / 16 */
    int rx = (2 * t->vx[0] + (t->vx[1] - t->vx[0] + t->vx[2] - t->vx[0]) / 2) / 16 - 1;
    int ry = (2 * t->vy[0] + (t->vy[1] - t->vy[0] + t->vy[2] - t->vy[0]) / 2) / 16 - 1;
    uint32_t off[2][RAST_ATTRS], k4[RAST_ATTRS], vr[RAST_ATTRS];
    int64_t er[3];
    uint32_t cycles = 0;

    if (u->x0 >= u->x1 || u->y0 >= u->y1) {
        return 0;
    }
    for (int a = 0; a < RAST_ATTRS; a++) {
        for (int i = 0; i < 2; i++) {
            off[i][a] = t->dx[a] * (uint32_t)tx[i] + t->dy[a] * (uint32_t)ty[i];
        }
        k4[a] = plane_at(t, a, u->x0, u->y0) + plane_at(t, a, rx - u->x0, ry - u->y0);
        vr[a] = plane_at(t, a, u->x0, u->y0);
    }
    for (int k = 0; k < 3; k++) {
        er[k] = u->c[k];
    }
    for (int y = u->y0; y < u->y1; y++) {
        int64_t e[3] = {er[0], er[1], er[2]};
        uint32_t v[RAST_ATTRS], w[RAST_ATTRS];
        uint32_t ntl = 0, nbr = 0;

        for (int a = 0; a < RAST_ATTRS; a++) {
            v[a] = vr[a];
        }
        for (int x = u->x0; x < u->x1; x++) {
            if (e[0] >= 0 && e[1] >= 0 && e[2] >= 0) {
                ntl++;
                emit(d, x, y, v);
                for (int i = 0; i < 2; i++) {
                    for (int a = 0; a < RAST_ATTRS; a++) {
                        w[a] = v[a] + off[i][a];
                    }
                    emit(d, x + tx[i], y + ty[i], w);
                }
            }
            if (e[0] + u->br[0] >= 0 && e[1] + u->br[1] >= 0 && e[2] + u->br[2] >= 0) {
                nbr++;
                for (int a = 0; a < RAST_ATTRS; a++) {
                    w[a] = k4[a] - v[a];
                }
                emit(d, rx - x, ry - y, w);
            }
            for (int k = 0; k < 3; k++) {
                e[k] += u->a[k];
            }
            for (int a = 0; a < RAST_ATTRS; a++) {
                v[a] += t->dx[a];
            }
        }
        cycles += (ntl > nbr ? ntl : nbr) > 0 ? (ntl > nbr ? ntl : nbr) : 1u;
        npix[0] += ntl;
        npix[1] += ntl;
        npix[2] += ntl;
        npix[3] += nbr;
        next_row(t, u, er, vr);
    }
    return cycles;
}

/* A bbox coordinate inside the guard band (hal/rast_cmd.h). */
static int
in_guard_px(int v)
{
    return v >= -RAST_GUARD_PX && v <= RAST_GUARD_PX;
}

static int
decode(struct tri *t, const uint32_t *w)
{
    uint32_t flags = w[RAST_TRI_FLAGS];

    t->bx0 = RAST_LO16(w[RAST_TRI_BBOX_X]);
    t->bx1 = RAST_HI16(w[RAST_TRI_BBOX_X]);
    t->by0 = RAST_LO16(w[RAST_TRI_BBOX_Y]);
    t->by1 = RAST_HI16(w[RAST_TRI_BBOX_Y]);
    if (!in_guard_px(t->bx0) || !in_guard_px(t->bx1) || !in_guard_px(t->by0) ||
        !in_guard_px(t->by1)) {
        return -(int)RAST_STATUS_ERROR_GUARD_BAND;
    }
    for (int k = 0; k < 3; k++) {
        const uint32_t *e = &w[RAST_TRI_EDGE + 4 * k];

        t->a[k] = (int32_t)e[0];
        t->b[k] = (int32_t)e[1];
        t->c[k] = (int64_t)(((uint64_t)e[3] << 32) | e[2]);
        t->bias[k] = (flags & RAST_DRAW_TL(k)) ? 0 : -1;
        if (t->a[k] > RAST_GUARD_AB || t->a[k] < -RAST_GUARD_AB || t->b[k] > RAST_GUARD_AB ||
            t->b[k] < -RAST_GUARD_AB || t->c[k] >= RAST_GUARD_C || t->c[k] <= -RAST_GUARD_C) {
            return -(int)RAST_STATUS_ERROR_GUARD_BAND;
        }
        t->vx[k] = RAST_LO16(w[RAST_TRI_VERT + k]);
        t->vy[k] = RAST_HI16(w[RAST_TRI_VERT + k]);
    }
    for (int a = 0; a < RAST_ATTRS; a++) {
        t->s[a] = w[RAST_TRI_ATTR + 3 * a];
        t->dx[a] = w[RAST_TRI_ATTR + 3 * a + 1];
        t->dy[a] = w[RAST_TRI_ATTR + 3 * a + 2];
    }
    if ((flags & ~(RAST_DRAW_MODE_MASK | RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE | RAST_DRAW_TL_MASK)) != 0 ||
        (flags & RAST_DRAW_MODE_MASK) > RAST_MODE_SIERP) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    return 0;
}

int64_t
rast_tri_exec(struct rast_model *m, struct rast_draw *d, const uint32_t *w)
{
    struct tri t;
    struct unit box, u[4];
    uint32_t mode = w[RAST_TRI_FLAGS] & RAST_DRAW_MODE_MASK;
    uint32_t slowest = 0;
    int err = decode(&t, w);
    struct rast_model_tri_stats *st = &m->last_tri;

    if (err < 0) {
        return err;
    }
    /* The traversal box: bbox within the clip rectangle. */
    box.x0 = imax(t.bx0, d->cx0);
    box.x1 = imin(t.bx1, d->cx1);
    box.y0 = imax(t.by0, d->cy0);
    box.y1 = imin(t.by1, d->cy1);
    for (int k = 0; k < 3; k++) {
        box.a[k] = t.a[k];
        box.b[k] = t.b[k];
        box.c[k] = edge_at(&t, k, box.x0, box.y0) + t.bias[k];
    }
    st->mode = mode;
    st->replay = 0;
    for (int i = 0; i < 4; i++) {
        st->unit_cycles[i] = 0;
        st->unit_pixels[i] = 0;
    }
    if (mode == RAST_MODE_SIERP) {
        int64_t dd = t.c[0] + t.c[1] + t.c[2];

        if (t.a[0] + t.a[1] + t.a[2] != 0 || t.b[0] + t.b[1] + t.b[2] != 0 || dd <= 0) {
            return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
        }
        sierp_units(&t, dd, &box, u);
        if (replay_valid(&t, &box)) {
            st->replay = 1;
            slowest = replay(d, &t, &u[1], st->unit_pixels);
            for (int i = 0; i < 4; i++) {
                st->unit_cycles[i] = slowest;
            }
        } else {
            for (int i = 0; i < 4; i++) {
                st->unit_cycles[i] = walk(d, &t, &u[i], 1, &st->unit_pixels[i]);
                slowest = st->unit_cycles[i] > slowest ? st->unit_cycles[i] : slowest;
            }
        }
    } else {
        slowest = walk(d, &t, &box, mode == RAST_MODE_EVENODD ? 2 : 1, &st->unit_pixels[0]);
        st->unit_cycles[0] = slowest;
    }
    m->regs[RAST_PERF_PIXELS / 4u] += d->pixels;
    m->regs[RAST_PERF_ZREJECT / 4u] += d->zrejected;
    st->cycles = RAST_CYC_CMD_BASE + (RAST_TRI_WORDS + RAST_CYC_FETCH_WPC - 1) / RAST_CYC_FETCH_WPC +
                 slowest;
    return st->cycles;
}
