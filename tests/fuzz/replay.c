/*
 * tests/fuzz/replay.c - the plain (non-libFuzzer) driver of a fuzz harness: runs
 * LLVMFuzzerTestOneInput once on every file of the directories it is given, so the committed
 * corpus and every regression input (tests/fuzz/regress/<harness>/) are replayed by `make test`
 * with gcc's ASan/UBSan, without libFuzzer.
 *
 * Usage: replay [DIR|FILE]...   (default: the directories compiled in as FUZZ_REPLAY_DIRS)
 * Prints one check line per input (tests/target/check.h): reaching it is the check, since a
 * harness invariant, a crash or a sanitizer report aborts the program, and the runner counts
 * that as a failure (the last "run" line names the input).
 * A missing directory or no input at all is a failure too: a replay that replays nothing
 * proves nothing.
 */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tests/fuzz/fuzz.h"
#include "tests/target/check.h"

#ifndef FUZZ_REPLAY_DIRS
#define FUZZ_REPLAY_DIRS ""
#endif

__attribute__((weak)) int LLVMFuzzerInitialize(int *argc, char ***argv);

static unsigned replayed;

static int
cmp_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void
run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf = NULL;
    long n;

    if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 ||
        fseek(f, 0, SEEK_SET) != 0) {
        CHECK(0, "cannot read %s: %s", path, strerror(errno));
        if (f != NULL) {
            fclose(f);
        }
        return;
    }
    /* Exactly n bytes, so ASan sees a read past the input as an overflow. */
    buf = malloc(n > 0 ? (size_t)n : 1);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        CHECK(0, "cannot read %s", path);
        free(buf);
        fclose(f);
        return;
    }
    fclose(f);
    printf("run %s (%ld bytes)\n", path, n);
    fflush(stdout);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    CHECK(1, "%s", path);
    replayed++;
}

static void
run_path(const char *path)
{
    struct stat st;
    DIR *d;
    struct dirent *e;
    char **names = NULL;
    size_t n = 0, cap = 0;

    if (stat(path, &st) != 0) {
        CHECK(0, "%s: %s", path, strerror(errno));
        return;
    }
    if (!S_ISDIR(st.st_mode)) {
        run_file(path);
        return;
    }
    d = opendir(path);
    if (d == NULL) {
        CHECK(0, "%s: %s", path, strerror(errno));
        return;
    }
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.' || strcmp(e->d_name, "README") == 0) {
            continue; /* ., .., .gitkeep and the directory's own notes */
        }
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            names = realloc(names, cap * sizeof(*names));
            if (names == NULL) {
                abort();
            }
        }
        names[n] = malloc(strlen(path) + strlen(e->d_name) + 2);
        if (names[n] == NULL) {
            abort();
        }
        sprintf(names[n], "%s/%s", path, e->d_name);
        n++;
    }
    closedir(d);
    if (n > 1) {
        qsort(names, n, sizeof(*names), cmp_names);
    }
    for (size_t i = 0; i < n; i++) {
        run_file(names[i]);
        free(names[i]);
    }
    free(names);
}

int
main(int argc, char **argv)
{
    char dirs[] = FUZZ_REPLAY_DIRS;

    if (LLVMFuzzerInitialize != NULL) {
        LLVMFuzzerInitialize(&argc, &argv);
    }
    if (argc > 1) {
        for (int i = 1; i < argc; i++) {
            run_path(argv[i]);
        }
    } else {
        for (char *tok = strtok(dirs, " "); tok != NULL; tok = strtok(NULL, " ")) {
            run_path(tok);
        }
    }
    if (replayed == 0) {
        CHECK(0, "no input was replayed");
    }
    return check_done();
}
