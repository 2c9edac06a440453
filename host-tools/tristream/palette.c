/*
 * host-tools/tristream/palette.c - face colours to device materials (see palette.h).
 */
#include "host-tools/tristream/palette.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/ref/ref.h"
#include "host-tools/tristream/tool.h"

struct entry {
    uint32_t key;   /* r << 16 | g << 8 | b */
    size_t weight;  /* triangles of this colour */
    uint16_t box;
};

struct box {
    size_t lo, hi; /* entries [lo, hi) */
};

static int sort_channel; /* qsort has no context argument: 0..2 by channel, 3 by key */

static unsigned
channel(uint32_t key, int c)
{
    return (key >> (16 - 8 * c)) & 0xFFu;
}

static int
cmp_entry(const void *pa, const void *pb)
{
    const struct entry *a = pa, *b = pb;

    if (sort_channel < 3 && channel(a->key, sort_channel) != channel(b->key, sort_channel)) {
        return channel(a->key, sort_channel) < channel(b->key, sort_channel) ? -1 : 1;
    }
    return a->key < b->key ? -1 : a->key > b->key;
}

/* The box and channel with the widest range among boxes of two or more colours; -1 if none. */
static int
widest(const struct entry *e, const struct box *b, size_t nbox, int *chan)
{
    unsigned best = 0;
    int found = -1, c;
    size_t k, i;

    for (k = 0; k < nbox; k++) {
        for (c = 0; c < 3 && b[k].hi - b[k].lo > 1; c++) {
            unsigned lo = 255, hi = 0;

            for (i = b[k].lo; i < b[k].hi; i++) {
                unsigned v = channel(e[i].key, c);

                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
            if (found < 0 || hi - lo > best) {
                best = hi - lo;
                found = (int)k;
                *chan = c;
            }
        }
    }
    return found;
}

/* Splits box B at its weighted median along CHAN into B and a new box NB. */
static void
split(struct entry *e, struct box *b, struct box *nb, int chan)
{
    size_t total = 0, acc = 0, i, m;

    sort_channel = chan;
    qsort(e + b->lo, b->hi - b->lo, sizeof(*e), cmp_entry);
    for (i = b->lo; i < b->hi; i++) {
        total += e[i].weight;
    }
    /* m: the first entry of the upper half, lo < m < hi (both halves keep a colour). */
    for (m = b->lo + 1; m < b->hi - 1; m++) {
        acc += e[m - 1].weight;
        if (2 * acc >= total) {
            break;
        }
    }
    nb->lo = m;
    nb->hi = b->hi;
    b->hi = m;
}

size_t
palette_build(const double (*rgb)[3], size_t n, size_t max, uint8_t (*pal)[3], uint16_t *index)
{
    struct entry *e, probe, *hit;
    struct box *b;
    size_t ne = 0, nbox, i, k;
    int c, chan = 0;

    if (n == 0) {
        return 0;
    }
    e = tool_calloc(n, sizeof(*e));
    for (i = 0; i < n; i++) {
        e[i].key = ref_pack_rgb(rgb[i]);
        e[i].weight = 1;
    }
    sort_channel = 3;
    qsort(e, n, sizeof(*e), cmp_entry);
    for (i = 0; i < n; i++) {
        if (ne > 0 && e[ne - 1].key == e[i].key) {
            e[ne - 1].weight++;
        } else {
            e[ne++] = e[i];
        }
    }
    b = tool_calloc(max, sizeof(*b));
    b[0].lo = 0;
    b[0].hi = ne;
    nbox = 1;
    if (ne <= max) {
        /* Every colour its own entry, exactly. */
        for (i = 0; i < ne; i++) {
            b[i].lo = i;
            b[i].hi = i + 1;
        }
        nbox = ne;
    }
    while (nbox < max) {
        int w = widest(e, b, nbox, &chan);

        if (w < 0) {
            break;
        }
        split(e, &b[w], &b[nbox], chan);
        nbox++;
    }
    for (k = 0; k < nbox; k++) {
        double sum[3] = {0, 0, 0};
        size_t wsum = 0;

        for (i = b[k].lo; i < b[k].hi; i++) {
            for (c = 0; c < 3; c++) {
                sum[c] += (double)channel(e[i].key, c) * (double)e[i].weight;
            }
            wsum += e[i].weight;
            e[i].box = (uint16_t)k;
        }
        for (c = 0; c < 3; c++) {
            pal[k][c] = (uint8_t)nearbyint(sum[c] / (double)wsum);
        }
    }
    sort_channel = 3;
    qsort(e, ne, sizeof(*e), cmp_entry);
    for (i = 0; i < n; i++) {
        probe.key = ref_pack_rgb(rgb[i]);
        hit = bsearch(&probe, e, ne, sizeof(*e), cmp_entry);
        index[i] = hit ? hit->box : 0; /* always found: every colour was entered */
    }
    free(b);
    free(e);
    return nbox;
}
