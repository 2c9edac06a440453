/*
 * host-tools/tristream/trifile.c - parser for the .tri raw triangle list (see trifile.h).
 *
 * Line-oriented, with a line number in every message; any number that is not finite or out of
 * its range rejects the file, so a typo never renders as a plausible-looking frame.
 */
#include "host-tools/tristream/trifile.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "host-tools/tristream/text.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/view.h"

#define TRI_NUMS 18

struct parser {
    const char *path;
    unsigned long line;
    int width, height;
};

static int
perr(const struct parser *p, const char *fmt, const char *what, double v)
{
    fprintf(stderr, "tristream: %s:%lu: ", p->path, p->line);
    fprintf(stderr, fmt, what, v);
    fputc('\n', stderr);
    return EXIT_INPUT;
}

/* Parses exactly N numbers from S; returns the count found (N + 1 means "too many"). */
static int
numbers(char *s, double *out, int n)
{
    int i = 0;
    char *end;

    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r') {
            s++;
        }
        if (*s == '\0' || *s == '#') {
            return i;
        }
        if (i == n) {
            return n + 1;
        }
        errno = 0;
        out[i] = strtod(s, &end);
        if (end == s || (*end != '\0' && *end != ' ' && *end != '\t' && *end != '\r' &&
                         *end != '#')) {
            return -(i + 1);
        }
        i++;
        s = end;
    }
}

static int
vertex(const struct parser *p, const double *v, int lit, int k, struct screen_vertex *out)
{
    static const char *names[3] = {"first", "second", "third"};
    double len;
    int i;

    for (i = 0; i < 6; i++) {
        if (!isfinite(v[i])) {
            return perr(p, "the %s vertex has a non-finite number%.0s", names[k], 0);
        }
    }
    if (v[0] < -VIEW_GUARD || v[0] > p->width + VIEW_GUARD || v[1] < -VIEW_GUARD ||
        v[1] > p->height + VIEW_GUARD) {
        fprintf(stderr,
                "tristream: %s:%lu: the %s vertex (%g, %g) is outside the guard band "
                "[%d, %d] x [%d, %d]\n",
                p->path, p->line, names[k], v[0], v[1], -VIEW_GUARD, p->width + VIEW_GUARD,
                -VIEW_GUARD, p->height + VIEW_GUARD);
        return EXIT_INPUT;
    }
    if (v[2] < 0.0 || v[2] > 1.0) {
        return perr(p, "the %s vertex has z = %g, outside [0, 1]", names[k], v[2]);
    }
    out->x = v[0];
    out->y = v[1];
    out->z = v[2];
    if (lit) {
        len = sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
        if (!(len > 1e-12)) {
            return perr(p, "the %s vertex has a zero normal%.0s", names[k], 0);
        }
        if (!isfinite(len)) { /* e.g. 1e308: the squares overflow (tests/fuzz/regress/trifile) */
            return perr(p, "the %s vertex has a normal too long to normalize%.0s", names[k], 0);
        }
        for (i = 0; i < 3; i++) {
            out->n[i] = v[3 + i] / len;
        }
    } else {
        for (i = 0; i < 3; i++) {
            if (v[3 + i] < 0.0 || v[3 + i] > 255.0) {
                return perr(p, "the %s vertex has a colour component %g outside 0-255", names[k],
                            v[3 + i]);
            }
            out->rgb[i] = v[3 + i];
        }
    }
    return 0;
}

static int
record(struct parser *p, char *rest, int lit, struct screen *s)
{
    double v[TRI_NUMS];
    struct screen_tri t;
    int n, k, rc;

    n = numbers(rest, v, TRI_NUMS);
    if (n < 0) {
        fprintf(stderr, "tristream: %s:%lu: number %d of '%s' is not a number\n", p->path,
                p->line, -n, lit ? "trin" : "tri");
        return EXIT_INPUT;
    }
    if (n != TRI_NUMS) {
        fprintf(stderr, "tristream: %s:%lu: '%s' takes %d numbers, found %s%d\n", p->path,
                p->line, lit ? "trin" : "tri", TRI_NUMS, n > TRI_NUMS ? "more than " : "",
                n > TRI_NUMS ? TRI_NUMS : n);
        return EXIT_INPUT;
    }
    memset(&t, 0, sizeof(t));
    t.kind = lit ? SCREEN_TRI_LIT : SCREEN_TRI_COLOR;
    for (k = 0; k < 3; k++) {
        rc = vertex(p, v + 6 * k, lit, k, &t.v[k]);
        if (rc) {
            return rc;
        }
    }
    screen_push(s, &t);
    return 0;
}

static int
size_line(struct parser *p, char *rest, const struct screen *s, int force_size)
{
    double v[2];
    int n = numbers(rest, v, 2);

    if (n != 2) {
        fprintf(stderr, "tristream: %s:%lu: 'size' takes 2 numbers (width height)\n", p->path,
                p->line);
        return EXIT_INPUT;
    }
    if (s->ntri) {
        fprintf(stderr, "tristream: %s:%lu: 'size' must come before the first triangle\n",
                p->path, p->line);
        return EXIT_INPUT;
    }
    if (v[0] != floor(v[0]) || v[1] != floor(v[1]) || v[0] < 1 || v[1] < 1 ||
        v[0] > SCREEN_MAX_DIM || v[1] > SCREEN_MAX_DIM) {
        fprintf(stderr, "tristream: %s:%lu: 'size' needs whole numbers in 1..%d\n", p->path,
                p->line, SCREEN_MAX_DIM);
        return EXIT_INPUT;
    }
    if (!force_size) {
        p->width = (int)v[0];
        p->height = (int)v[1];
    }
    return 0;
}

/* Opens PATH for reading if it is a regular file; otherwise says why and returns NULL. A
 * device (/dev/zero behind a .tri name) would be read without end and a FIFO would block, so
 * they are refused at once, as the mesh path does. O_NONBLOCK keeps the open itself from
 * waiting on a FIFO; it means nothing for the regular file that is then read. */
static FILE *
open_regular(const char *path)
{
    struct stat st;
    FILE *f;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);

    if (fd < 0) {
        tool_error(EXIT_INPUT, "%s: %s", path, strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        tool_error(EXIT_INPUT, "%s: not a regular file", path);
        close(fd);
        return NULL;
    }
    f = fdopen(fd, "r");
    if (!f) {
        tool_error(EXIT_INPUT, "%s: %s", path, strerror(errno));
        close(fd);
    }
    return f;
}

int
trifile_match(const char *path)
{
    size_t n = strlen(path);

    return n > 4 && strcmp(path + n - 4, ".tri") == 0;
}

int
trifile_load(const char *path, int width, int height, int force_size, struct screen *s)
{
    struct parser p = {path, 0, width, height};
    char *buf = NULL, *word, *rest;
    size_t cap = 0;
    ssize_t len;
    FILE *f;
    int rc = 0;

    screen_init(s, width, height);
    f = open_regular(path);
    if (!f) {
        screen_free(s);
        return EXIT_INPUT;
    }
    while (rc == 0 && (len = getline(&buf, &cap, f)) >= 0) {
        p.line++;
        if (strlen(buf) != (size_t)len) {
            fprintf(stderr, "tristream: %s:%lu: NUL byte in the line\n", path, p.line);
            rc = EXIT_INPUT;
            break;
        }
        buf[strcspn(buf, "\n")] = '\0';
        word = buf + strspn(buf, " \t\r");
        if (*word == '\0' || *word == '#') {
            continue;
        }
        rest = word + strcspn(word, " \t\r");
        if (*rest) {
            *rest++ = '\0';
        }
        if (strcmp(word, "size") == 0) {
            rc = size_line(&p, rest, s, force_size);
        } else if (strcmp(word, "tri") == 0) {
            rc = record(&p, rest, 0, s);
        } else if (strcmp(word, "trin") == 0) {
            rc = record(&p, rest, 1, s);
        } else {
            char safe[48]; /* the file's bytes, escaped: never raw to the terminal */

            fprintf(stderr,
                    "tristream: %s:%lu: unknown record '%s' (expected size, tri or trin)\n",
                    path, p.line, text_safe(safe, sizeof(safe), word, 40));
            rc = EXIT_INPUT;
        }
    }
    if (rc == 0 && ferror(f)) {
        rc = tool_error(EXIT_INPUT, "%s: read error", path);
    }
    free(buf);
    fclose(f);
    if (rc == 0 && s->ntri == 0) {
        rc = tool_error(EXIT_INPUT, "%s: the scene has no triangles", path);
    }
    s->width = p.width;
    s->height = p.height;
    if (rc) {
        screen_free(s);
    }
    return rc;
}
