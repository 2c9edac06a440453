/*
 * host-tools/tristream/text.c - JSON string literals and terminal-safe echoes (see text.h).
 */
#include "host-tools/tristream/text.h"

#include <string.h>

/* Length of the well-formed UTF-8 sequence starting at S (2-4 bytes: no overlong form, no
 * surrogate, nothing above U+10FFFF, RFC 3629 table), or 0. */
static size_t
utf8_seq(const unsigned char *s)
{
    unsigned char c = s[0];
    unsigned char lo = 0x80, hi = 0xBF;
    size_t n, i;

    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        lo = c == 0xE0 ? 0xA0 : 0x80;
        hi = c == 0xED ? 0x9F : 0xBF;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        lo = c == 0xF0 ? 0x90 : 0x80;
        hi = c == 0xF4 ? 0x8F : 0xBF;
    } else {
        return 0;
    }
    if (s[1] < lo || s[1] > hi) {
        return 0;
    }
    for (i = 2; i < n; i++) {
        if (s[i] < 0x80 || s[i] > 0xBF) {
            return 0;
        }
    }
    return n;
}

void
text_json_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;

    fputc('"', f);
    while (*p) {
        size_t n = *p >= 0x80 ? utf8_seq(p) : 0;

        if (n > 0) {
            fwrite(p, 1, n, f);
            p += n;
            continue;
        }
        if (*p == '"' || *p == '\\') {
            fprintf(f, "\\%c", *p);
        } else if (*p < 0x20 || *p >= 0x7F) {
            fprintf(f, "\\u%04x", *p);
        } else {
            fputc(*p, f);
        }
        p++;
    }
    fputc('"', f);
}

char *
text_safe(char *out, size_t cap, const char *in, size_t max_in)
{
    static const char hex[] = "0123456789abcdef";
    size_t o = 0, i;

    if (cap < 4) {
        if (cap > 0) {
            out[0] = '\0';
        }
        return out;
    }
    for (i = 0; i < max_in && in[i]; i++) {
        unsigned char c = (unsigned char)in[i];
        size_t need = c >= 0x20 && c < 0x7F && c != '\\' ? 1 : 4;

        if (o + need + 4 > cap) { /* this byte, "..." and the terminator must fit */
            break;
        }
        if (need == 1) {
            out[o++] = (char)c;
        } else {
            out[o++] = '\\';
            out[o++] = 'x';
            out[o++] = hex[c >> 4];
            out[o++] = hex[c & 15];
        }
    }
    if (in[i] != '\0') { /* cut short (by max_in or by cap): room was kept for the mark */
        memcpy(out + o, "...", 3);
        o += 3;
    }
    out[o] = '\0';
    return out;
}
