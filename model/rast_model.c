/*
 * model/rast_model.c: the model's register file (built from hal/rast_regs.def), its
 * command processor (ring fetch, validation, errors) and its timing (modelled completion times).
 * Triangles are in rast_tri.c, the pixel pipeline in rast_draw.c.
 */
#include "model/rast_model.h"

#include <stddef.h>
#include <string.h>

#include "hal/bits.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "hal/rast_cmd.h"
#include "hal/timer.h"
#include "model/rast_draw.h"

/* The register table, straight from the one description. */
enum { ACC_RO, ACC_RW, ACC_W1C, ACC_WO };
#define RO  ACC_RO
#define RW  ACC_RW
#define W1C ACC_W1C
#define WO  ACC_WO

struct field_desc {
    uint8_t off;
    uint8_t acc;
    uint32_t mask;
    uint32_t reset;
};

static const struct field_desc fields[] = {
#define RAST_REG(n, o, d)
#define RAST_FIELD(r, n, msb, lsb, a, rs, d) {RAST_##r, a, GENMASK(msb, lsb), (uint32_t)(rs) << (lsb)},
#define RAST_VALUE(r, f, n, v, d)
#include "hal/rast_regs.def"
#undef RAST_REG
#undef RAST_FIELD
#undef RAST_VALUE
};
#undef RO
#undef RW
#undef W1C
#undef WO

#define REG(m, name) ((m)->regs[RAST_##name / 4u])

static uint32_t
acc_mask(uint32_t off, int acc)
{
    uint32_t mask = 0;

    for (size_t i = 0; i < ARRAY_SIZE(fields); i++) {
        if (fields[i].off == off && fields[i].acc == acc) {
            mask |= fields[i].mask;
        }
    }
    return mask;
}

static void
reset_regs(struct rast_model *m)
{
    memset(m->regs, 0, sizeof(m->regs));
    for (size_t i = 0; i < ARRAY_SIZE(fields); i++) {
        m->regs[fields[i].off / 4u] |= fields[i].reset & fields[i].mask;
    }
    m->free_at = 0;
    m->consumed = 0;
    m->cmd_index = 0;
    m->nstamps = 0;
    memset(&m->last_tri, 0, sizeof(m->last_tri));
}

static uint64_t
default_clock(void *ctx)
{
    (void)ctx;
    return timer_instret64();
}

void
rast_model_init(struct rast_model *m)
{
    memset(m, 0, sizeof(*m));
    m->clock = default_clock;
    m->map = dma_ptr;
    reset_regs(m);
}

void
rast_model_set_clock(struct rast_model *m, uint64_t (*clock)(void *ctx), void *ctx)
{
    m->clock = clock;
    m->clock_ctx = ctx;
}

/* --- timing --------------------------------------------------------------------------------- */

/* Retires every stamp whose completion time has passed. */
static void
advance(struct rast_model *m, uint64_t now)
{
    uint32_t n = 0;

    while (n < m->nstamps && m->stamp[n].t <= now) {
        const struct rast_model_stamp *s = &m->stamp[n];

        REG(m, RING_HEAD) = s->head;
        if (s->has_fence) {
            REG(m, FENCE) = s->fence;
            REG(m, IRQ_STATUS) |= RAST_IRQ_STATUS_FENCE;
        }
        n++;
    }
    if (n > 0) {
        memmove(m->stamp, m->stamp + n, (m->nstamps - n) * sizeof(m->stamp[0]));
        m->nstamps -= n;
        if (m->nstamps == 0) {
            REG(m, IRQ_STATUS) |= RAST_IRQ_STATUS_IDLE;
        }
    }
    if (m->free_at > now) {
        REG(m, STATUS) |= RAST_STATUS_BUSY;
    } else {
        REG(m, STATUS) &= ~RAST_STATUS_BUSY;
    }
}

/* Queues a completion stamp; when the queue is full, halves its resolution (merging pairs into
 * the later one, which only makes RING_HEAD and FENCE appear later, never earlier). */
static void
push_stamp(struct rast_model *m, uint64_t t, uint32_t head, int has_fence, uint32_t fence)
{
    struct rast_model_stamp *s;

    if (m->nstamps == RAST_MODEL_STAMPS) {
        for (uint32_t i = 0; i < RAST_MODEL_STAMPS / 2; i++) {
            struct rast_model_stamp a = m->stamp[2 * i], b = m->stamp[2 * i + 1];

            if (!b.has_fence && a.has_fence) {
                b.has_fence = 1;
                b.fence = a.fence;
            }
            m->stamp[i] = b;
        }
        m->nstamps = RAST_MODEL_STAMPS / 2;
    }
    s = &m->stamp[m->nstamps++];
    s->t = t;
    s->head = head;
    s->has_fence = (uint32_t)has_fence;
    s->fence = fence;
}

/* --- commands ------------------------------------------------------------------------------- */

static uint64_t
cmd_cost(uint32_t len)
{
    return RAST_CYC_CMD_BASE + (len + RAST_CYC_FETCH_WPC - 1) / RAST_CYC_FETCH_WPC;
}

static void
halt(struct rast_model *m, uint32_t code, uint32_t offset)
{
    REG(m, STATUS) = (REG(m, STATUS) & RAST_STATUS_BUSY) | RAST_STATUS_HALTED |
                     FIELD_PREP(RAST_STATUS_ERROR, code);
    REG(m, ERR_INDEX) = m->cmd_index;
    REG(m, ERR_OFFSET) = offset;
    REG(m, IRQ_STATUS) |= RAST_IRQ_STATUS_ERROR;
}

/* SPAN and PIXELS: the run [x0, x0 + n) of row y must lie inside the framebuffer. */
static int
run_inside(const struct rast_draw *d, int x0, int y, int n)
{
    return y >= 0 && (uint32_t)y < d->height && x0 >= 0 && n >= 0 &&
           (uint32_t)x0 + (uint32_t)n <= d->width;
}

static int64_t
exec_span(struct rast_model *m, const uint32_t *w)
{
    struct rast_draw d;
    int x0 = RAST_LO16(w[RAST_SPAN_XY]), y = RAST_HI16(w[RAST_SPAN_XY]);
    int n = (int)(w[RAST_SPAN_COUNT] & 0xffffu);
    uint32_t flags = w[RAST_SPAN_COUNT] >> 16;
    uint32_t v[RAST_ATTRS];
    int err = rast_draw_begin(m, &d, flags);

    if (err < 0) {
        return err;
    }
    if ((flags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) != 0) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    if (!run_inside(&d, x0, y, n)) {
        return -(int)RAST_STATUS_ERROR_SPAN_OUTSIDE;
    }
    for (int a = 0; a < RAST_ATTRS; a++) {
        v[a] = w[RAST_SPAN_ATTR + 2 * a];
    }
    for (int x = x0; x < x0 + n; x++) {
        if (x >= d.cx0 && x < d.cx1 && y >= d.cy0 && y < d.cy1) {
            rast_draw_pixel(&d, x, y, v);
        }
        for (int a = 0; a < RAST_ATTRS; a++) {
            v[a] += w[RAST_SPAN_ATTR + 2 * a + 1];
        }
    }
    REG(m, PERF_PIXELS) += d.pixels;
    REG(m, PERF_ZREJECT) += d.zrejected;
    return cmd_cost(RAST_SPAN_WORDS) + (uint64_t)(n > 0 ? n : 1);
}

static int64_t
exec_pixels(struct rast_model *m, const uint32_t *w, uint32_t len)
{
    struct rast_draw d;
    int x0 = RAST_LO16(w[RAST_PIXELS_XY]), y = RAST_HI16(w[RAST_PIXELS_XY]);
    uint32_t n = w[RAST_PIXELS_COUNT] & 0xffffu;
    uint32_t flags = w[RAST_PIXELS_COUNT] >> 16;
    uint32_t hdr = RAST_PIXELS_HDR_LEN(flags);
    int err;

    if (len < hdr || len != hdr + n) {
        return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
    }
    err = rast_draw_begin(m, &d, flags);
    if (err < 0) {
        return err;
    }
    if ((flags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) != 0) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    if (!run_inside(&d, x0, y, (int)n)) {
        return -(int)RAST_STATUS_ERROR_SPAN_OUTSIDE;
    }
    for (uint32_t i = 0; i < n; i++) {
        int x = x0 + (int)i;
        /* the TRI's plane arithmetic: wrapping int32 steps from the value at x0 */
        uint32_t z = hdr > RAST_PIXELS_HDR_WORDS ? w[RAST_PIXELS_ZS] + i * w[RAST_PIXELS_ZDX] : 0;

        if (x >= d.cx0 && x < d.cx1 && y >= d.cy0 && y < d.cy1 && rast_draw_ztest(&d, x, y, z)) {
            rast_draw_rgb(&d, x, y, w[hdr + i]);
        }
    }
    REG(m, PERF_PIXELS) += d.pixels;
    REG(m, PERF_ZREJECT) += d.zrejected;
    /* Fetching the colours overlaps writing them (and the z test, pipelined like SPAN's):
     * 1 px per cycle after the header. */
    return cmd_cost(hdr) + (uint64_t)(n > 0 ? n : 1);
}

static int64_t
exec_clear(struct rast_model *m, const uint32_t *w)
{
    struct rast_draw d;
    uint32_t what = w[3];
    uint64_t area;
    int err = rast_draw_begin(m, &d, (what & RAST_CLEAR_DEPTH_BIT) ? RAST_DRAW_ZWRITE : 0);

    if (err < 0) {
        return err;
    }
    if ((what & ~(RAST_CLEAR_COLOR_BIT | RAST_CLEAR_DEPTH_BIT)) != 0) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    for (int y = d.cy0; y < d.cy1; y++) {
        for (int x = d.cx0; x < d.cx1; x++) {
            if (what & RAST_CLEAR_COLOR_BIT) {
                rast_draw_rgb(&d, x, y, w[1]);
            }
            if (what & RAST_CLEAR_DEPTH_BIT) {
                d.zb[(uint32_t)y * d.width + (uint32_t)x] = w[2] & RAST_Z_MAX;
            }
        }
    }
    area = (d.cx1 > d.cx0 && d.cy1 > d.cy0) ? (uint64_t)(d.cx1 - d.cx0) * (uint64_t)(d.cy1 - d.cy0) : 0;
    return cmd_cost(RAST_CLEAR_WORDS) + (area + RAST_CYC_CLEAR_PPC - 1) / RAST_CYC_CLEAR_PPC;
}

/* Runs one command at ring offset pos; returns its cost or -error code. Sets *fence. */
static int64_t
exec_one(struct rast_model *m, const uint32_t *w, uint32_t len, int *has_fence, uint32_t *fence)
{
    uint32_t op = w[0] & 0xffffu; /* reserved bits 15:8 must be zero */

    switch (op) {
    case RAST_OP_NOP:
        return (int64_t)cmd_cost(1);  /* padding is skipped, not fetched */
    case RAST_OP_TRI: {
        struct rast_draw d;
        int err;

        if (len != RAST_TRI_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        err = rast_draw_begin(m, &d, w[RAST_TRI_FLAGS] & (RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE));
        if (err < 0) {
            return err;
        }
        return rast_tri_exec(m, &d, w);
    }
    case RAST_OP_SPAN:
        if (len != RAST_SPAN_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        return exec_span(m, w);
    case RAST_OP_PIXELS:
        if (len < RAST_PIXELS_HDR_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        return exec_pixels(m, w, len);
    case RAST_OP_CLEAR:
        if (len != RAST_CLEAR_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        return exec_clear(m, w);
    case RAST_OP_TRI_V:
        if (len != RAST_TRI_V_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        return rast_setup_exec(m, w);
    case RAST_OP_FENCE:
        if (len != RAST_FENCE_WORDS) {
            return -(int)RAST_STATUS_ERROR_BAD_LENGTH;
        }
        *has_fence = 1;
        *fence = w[1];
        return (int64_t)cmd_cost(len);
    default:
        return -(int)RAST_STATUS_ERROR_BAD_OPCODE;
    }
}

/* The doorbell: takes every command in [consumed, tail). */
static void
doorbell(struct rast_model *m, uint64_t now)
{
    uint32_t size = REG(m, RING_SIZE);
    uint32_t tail = REG(m, RING_TAIL);
    uint32_t head = REG(m, RING_HEAD);
    uint32_t pos = m->consumed;
    uint64_t t = m->free_at > now ? m->free_at : now;
    const uint32_t *ring;

    if (!(REG(m, CTRL) & RAST_CTRL_ENABLE) || (REG(m, STATUS) & RAST_STATUS_HALTED) ||
        tail == pos) {
        return;
    }
    if (size < 16) {
        halt(m, RAST_STATUS_ERROR_BAD_CONFIG, pos);
        return;
    }
    if (tail >= size) {
        halt(m, RAST_STATUS_ERROR_TAIL_RANGE, pos);
        return;
    }
    /* Free space as the device sees it now: from the last taken word to the modelled HEAD. */
    if ((tail + size - pos) % size > (head + size - pos - 1) % size) {
        halt(m, RAST_STATUS_ERROR_RING_OVERFLOW, pos);
        return;
    }
    ring = m->map(REG(m, RING_BASE), size * 4u);
    if (ring == NULL) {
        halt(m, RAST_STATUS_ERROR_DMA, pos);
        return;
    }
    while (pos != tail) {
        uint32_t hdr = ring[pos];
        uint32_t len = RAST_CMD_LEN(hdr);
        uint32_t avail = tail > pos ? tail - pos : size - pos;
        int has_fence = 0;
        uint32_t fence = 0;
        int64_t cost;

        if (len == 0) {
            halt(m, RAST_STATUS_ERROR_BAD_LENGTH, pos);
            return;
        }
        if (len > size - pos) {
            halt(m, RAST_STATUS_ERROR_PAST_RING, pos);
            return;
        }
        if (len > avail) {
            halt(m, RAST_STATUS_ERROR_BAD_LENGTH, pos);
            return;
        }
        cost = exec_one(m, ring + pos, len, &has_fence, &fence);
        if (cost < 0) {
            halt(m, (uint32_t)-cost, pos);
            return;
        }
        pos = (pos + len) % size;
        t += (uint64_t)cost;
        REG(m, PERF_BUSY) += (uint32_t)cost;
        REG(m, PERF_CMDS) += 1;
        m->cmd_index++;
        m->consumed = pos;
        m->free_at = t;
        push_stamp(m, t, pos, has_fence, fence);
    }
}

/* --- register access ------------------------------------------------------------------------ */

uint32_t
rast_model_read(struct rast_model *m, uint32_t off)
{
    if ((off & 3u) != 0 || off / 4u >= RAST_MODEL_REGS) {
        return 0;
    }
    advance(m, m->clock(m->clock_ctx));
    return m->regs[off / 4u] & ~acc_mask(off, ACC_WO);
}

void
rast_model_write(struct rast_model *m, uint32_t off, uint32_t val)
{
    uint32_t rw, w1c, wo;
    uint64_t now;

    if ((off & 3u) != 0 || off / 4u >= RAST_MODEL_REGS) {
        return;
    }
    now = m->clock(m->clock_ctx);
    advance(m, now);
    rw = acc_mask(off, ACC_RW);
    w1c = acc_mask(off, ACC_W1C);
    wo = acc_mask(off, ACC_WO);
    if (off == RAST_CTRL && (val & wo & RAST_CTRL_SOFT_RESET)) {
        reset_regs(m);
        return;
    }
    m->regs[off / 4u] = (m->regs[off / 4u] & ~rw) | (val & rw);
    m->regs[off / 4u] &= ~(val & w1c);
    if (off == RAST_RING_TAIL || off == RAST_CTRL) {
        doorbell(m, now);
    }
}
