/*
 * host-tools/ref/png_io.c - RGB8 PNG read and write through libpng (see png_io.h).
 *
 * libpng reports errors by longjmp; every allocation that must survive a longjmp is made
 * before setjmp or recorded in a volatile pointer so the error path frees it. A failed write
 * loses nothing: an existing file keeps its bytes, only a file it created itself is removed,
 * device nodes and symlinks are left alone (open_output; tests/tristream/run.sh).
 */
#include "host-tools/ref/png_io.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* libpng's output through stdio, keeping the errno of a failed write (its own write
 * function reports only "Write Error"). */
struct png_out {
    FILE *f;
    int err;
};

static void
png_out_write(png_structp png, png_bytep data, size_t n)
{
    struct png_out *o = png_get_io_ptr(png);

    if (fwrite(data, 1, n, o->f) != n) {
        o->err = errno != 0 ? errno : EIO;
        png_error(png, "write failed");
    }
}

static void
png_out_flush(png_structp png)
{
    struct png_out *o = png_get_io_ptr(png);

    if (fflush(o->f) != 0) {
        o->err = errno != 0 ? errno : EIO;
        png_error(png, "flush failed");
    }
}

/* libpng's errors come back as return codes (the caller reports them once); its default
 * handler would also print "libpng error: ..." on stderr. */
static void
png_quiet_error(png_structp png, png_const_charp msg)
{
    (void)msg;
    png_longjmp(png, 1);
}

static void
png_quiet_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* Encodes the image into F. Returns 0, -ENOMEM, the -errno of a failed write, or -EIO. */
static int
png_encode(FILE *f, const uint8_t *rgb, int width, int height)
{
    png_structp png;
    png_infop info;
    struct png_out out = {f, 0};
    int j;

    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, png_quiet_error, png_quiet_warning);
    info = png != NULL ? png_create_info_struct(png) : NULL;
    if (info == NULL) {
        png_destroy_write_struct(&png, NULL);
        return -ENOMEM;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return out.err != 0 ? -out.err : -EIO;
    }
    png_set_write_fn(png, &out, png_out_write, png_out_flush);
    png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (j = 0; j < height; j++) {
        /* libpng's API takes a non-const row pointer but does not write through it. */
        png_write_row(png, (png_bytep)(uintptr_t)&rgb[(size_t)j * (size_t)width * 3]);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return 0;
}

/*
 * Where the bytes go, so that a failed write loses nothing:
 * - an existing regular file (not a symlink, one link): a temporary file next to it, renamed
 *   over it once complete; a failure leaves the old file as it was;
 * - a path that does not exist: created (O_EXCL tells that this call made it), removed again
 *   if the write fails;
 * - anything else that exists (a device node, a symlink to /proc/self/fd/1, a FIFO, a file
 *   with several links, or a regular file whose directory takes no temporary file): written
 *   in place and never removed.
 * Returns the descriptor or -errno; *tmp is the temporary name ("" when there is none).
 */
static int
open_output(const char *path, char *tmp, size_t tmp_cap, int *created)
{
    struct stat st;
    int fd;

    tmp[0] = '\0';
    *created = 0;
    if (lstat(path, &st) == 0 && S_ISREG(st.st_mode) && st.st_nlink == 1 &&
        (size_t)snprintf(tmp, tmp_cap, "%s.XXXXXX", path) < tmp_cap) {
        fd = mkstemp(tmp);
        if (fd >= 0 && fchmod(fd, st.st_mode & 07777) == 0) {
            return fd;
        }
        if (fd >= 0) {
            close(fd);
            unlink(tmp);
        }
    }
    tmp[0] = '\0';
    fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
        *created = 1;
        return fd;
    }
    if (errno == EEXIST) { /* O_CREAT for a dangling symlink, whose target is then made */
        fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    }
    return fd >= 0 ? fd : -errno;
}

int
ref_png_write(const char *path, const uint8_t *rgb, int width, int height)
{
    char tmp[PATH_MAX + 8];
    FILE *f;
    int err, fd, created;

    if (path == NULL || rgb == NULL || width < 1 || height < 1 || width > 0x7fffffff / 3) {
        return -EINVAL;
    }
    fd = open_output(path, tmp, sizeof(tmp), &created);
    if (fd < 0) {
        return fd;
    }
    f = fdopen(fd, "wb");
    if (f == NULL) {
        err = -errno;
        close(fd);
    } else {
        err = png_encode(f, rgb, width, height);
        if (err == 0 && fflush(f) != 0) {
            err = -errno;
        }
        if (fclose(f) != 0 && err == 0) {
            err = -errno;
        }
    }
    if (err == 0 && tmp[0] != '\0' && rename(tmp, path) != 0) {
        err = -errno;
    }
    if (err != 0 && (created || tmp[0] != '\0')) {
        unlink(tmp[0] != '\0' ? tmp : path);
    }
    return err;
}

int
ref_png_probe(const char *path)
{
    struct stat st;
    int fd;

    if (path == NULL || path[0] == '\0') {
        return -EINVAL;
    }
    fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
        close(fd);
        unlink(path); /* made here a moment ago: nobody else's file */
        return 0;
    }
    if (errno != EEXIST) {
        return -errno;
    }
    if (stat(path, &st) != 0) {
        return errno == ENOENT ? 0 : -errno; /* a dangling symlink: the write creates it */
    }
    if (S_ISDIR(st.st_mode)) {
        return -EISDIR;
    }
    return access(path, W_OK) == 0 ? 0 : -errno;
}

int
ref_png_read(const char *path, uint8_t **rgb, int *width, int *height, int max_dim)
{
    png_structp png;
    png_infop info;
    uint8_t *volatile buf = NULL;
    png_bytep *volatile rows = NULL;
    png_uint_32 w, h, j;
    int bit_depth, color_type;
    FILE *f;
    unsigned char sig[8];

    if (rgb == NULL) {
        return -EINVAL;
    }
    *rgb = NULL;
    if (path == NULL || width == NULL || height == NULL || max_dim < 1) {
        return -EINVAL;
    }
    f = fopen(path, "rb");
    if (f == NULL) {
        return -errno;
    }
    if (fread(sig, 1, sizeof(sig), f) != sizeof(sig) || png_sig_cmp(sig, 0, sizeof(sig)) != 0) {
        fclose(f);
        return -EIO;
    }
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, png_quiet_error, png_quiet_warning);
    info = png != NULL ? png_create_info_struct(png) : NULL;
    if (info == NULL) {
        png_destroy_read_struct(&png, NULL, NULL);
        fclose(f);
        return -ENOMEM;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        free(rows);
        free(buf);
        fclose(f);
        return -EIO;
    }
    png_init_io(png, f);
    png_set_sig_bytes(png, sizeof(sig));
    png_read_info(png, info);
    png_get_IHDR(png, info, &w, &h, &bit_depth, &color_type, NULL, NULL, NULL);
    if (w < 1 || h < 1 || w > (png_uint_32)max_dim || h > (png_uint_32)max_dim) {
        png_destroy_read_struct(&png, &info, NULL);
        fclose(f);
        return -EFBIG;
    }
    /* Normalize every colour type and depth to RGB8. */
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    png_set_packing(png);
    if (color_type == PNG_COLOR_TYPE_PALETTE) {
        png_set_palette_to_rgb(png);
    }
    if (color_type == PNG_COLOR_TYPE_GRAY || color_type == PNG_COLOR_TYPE_GRAY_ALPHA) {
        if (bit_depth < 8) {
            png_set_expand_gray_1_2_4_to_8(png);
        }
        png_set_gray_to_rgb(png);
    }
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != (size_t)w * 3) {
        png_destroy_read_struct(&png, &info, NULL);
        fclose(f);
        return -EIO;
    }
    buf = malloc((size_t)w * (size_t)h * 3);
    rows = malloc((size_t)h * sizeof(*rows));
    if (buf == NULL || rows == NULL) {
        png_destroy_read_struct(&png, &info, NULL);
        free(rows);
        free(buf);
        fclose(f);
        return -ENOMEM;
    }
    for (j = 0; j < h; j++) {
        rows[j] = &buf[(size_t)j * (size_t)w * 3];
    }
    png_read_image(png, rows);
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    fclose(f);
    *rgb = buf;
    *width = (int)w;
    *height = (int)h;
    return 0;
}
