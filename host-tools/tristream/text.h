/*
 * host-tools/tristream/text.h - untrusted text on its way out: JSON string literals and
 * terminal-safe echoes.
 *
 * Bytes from a device (the firmware id of HELLO_ACK), from a scene file (a .tri record word)
 * or from the command line (a path) may hold anything: quotes, control characters, escape
 * sequences, bytes that are not UTF-8. JSON output must stay valid JSON in valid UTF-8, and
 * messages must not send escape sequences to the user's terminal.
 */
#ifndef TRISTREAM_TEXT_H
#define TRISTREAM_TEXT_H

#include <stddef.h>
#include <stdio.h>

/* Writes S as a JSON string literal, quotes included: '"' and '\' escaped, control
 * characters and DEL as \u00XX, well-formed UTF-8 sequences kept, every other byte (not
 * UTF-8) as \u00XX (its Latin-1 reading), so the output is ASCII plus valid UTF-8. */
void text_json_string(FILE *f, const char *s);

/* Copies at most max_in bytes of IN into OUT (cap bytes, always terminated) with printable
 * ASCII kept and every other byte, backslash included, written as \xNN; returns OUT.
 * IN must be terminated; a copy cut short (by max_in or cap, whole escapes only) ends in
 * "...". */
char *text_safe(char *out, size_t cap, const char *in, size_t max_in);

#endif
