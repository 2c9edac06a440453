/*
 * tests/fuzz/lib_file.c - puts a fuzz input where a loader that takes a path can read it: a
 * file in a private temporary directory, removed at exit. The name's extension is chosen by
 * the caller (assimp picks its importer from it).
 */
#include "tests/fuzz/lib_file.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/fuzz/fuzz.h"

static char dir[256];
static char last[300];

static void
cleanup(void)
{
    if (last[0] != '\0') {
        unlink(last);
    }
    if (dir[0] != '\0') {
        rmdir(dir);
    }
}

const char *
fz_file_put(const uint8_t *data, size_t size, const char *ext)
{
    FILE *f;

    if (dir[0] == '\0') {
        const char *tmp = getenv("TMPDIR");

        snprintf(dir, sizeof(dir), "%s/fuzzfile.XXXXXX", tmp != NULL ? tmp : "/tmp");
        FZ_CHECK(mkdtemp(dir) != NULL, "cannot create a temporary directory in %s", dir);
        atexit(cleanup);
    }
    if (last[0] != '\0') {
        unlink(last);
    }
    snprintf(last, sizeof(last), "%s/input%s", dir, ext);
    f = fopen(last, "wb");
    FZ_CHECK(f != NULL && fwrite(data, 1, size, f) == size && fclose(f) == 0,
             "cannot write %s", last);
    return last;
}
