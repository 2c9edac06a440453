/*
 * host-tools/tristream/spin.c - `tristream spin` (spin.h).
 *
 * The camera is view.c's sphere fit (VIEW_FIT_SPHERE): it depends on the mesh's bounding sphere
 * about the box centre, not on the rotation, so every frame sees the mesh from the same eye and
 * only the model-view's rotation changes. max_err is the frame against the double reference of
 * the same view (view_project, stream_build, ref_render), when the frame is at hand (always with
 * --model, with --out-dir on a device).
 */
#include "host-tools/tristream/spin.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "host-tools/ref/metrics.h"
#include "host-tools/ref/png_io.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/fb.h"
#include "host-tools/tristream/retained.h"
#include "host-tools/tristream/tool.h"

/* The boards' clocks (boards/arty-a7, boards/ulx3s board.mk) for frames/s from device cycles. */
#define CLOCK_ARTY_HZ  100e6
#define CLOCK_ULX3S_HZ 50e6

/* The frame's max error against the reference of the same view (all channels). */
static int
frame_error(const struct mesh *m, const struct view_opts *v, const struct spin_opts *o,
            const uint8_t *rgb, int w, int h, double *max_err)
{
    struct screen s;
    struct stream f;
    struct ref_scene rs;
    struct ref_image img;
    struct ref_metrics met;
    int rc = view_project(m, v, &s);

    if (rc) {
        return rc;
    }
    stream_build(&f, &s, &o->light, o->method, o->brdf);
    stream_ref_scene(&f, &rs);
    memset(&img, 0, sizeof(img));
    rc = ref_render(&rs, &img);
    if (rc == 0 && ref_metrics_compute(&img, rgb, w, h, NULL, &met) == 0) {
        *max_err = met.max_err[3];
    } else {
        rc = tool_error(EXIT_INTERNAL, "the reference renderer refused frame's scene");
    }
    ref_image_free(&img);
    stream_ref_scene_free(&rs);
    stream_free(&f);
    screen_free(&s);
    return rc;
}

static int
write_png(const char *path, const uint8_t *rgb, int w, int h)
{
    int rc = ref_png_write(path, rgb, w, h);

    return rc ? tool_error(EXIT_OUTPUT, "%s: cannot write the PNG: %s", path, strerror(-rc)) : 0;
}

/* Tile k of the contact sheet (cols tiles a row). */
static void
sheet_put(uint8_t *sheet, unsigned cols, const uint8_t *rgb, int w, int h, unsigned k)
{
    size_t sw = (size_t)cols * (size_t)w * 3u;
    size_t x0 = (k % cols) * (size_t)w * 3u, y0 = (k / cols) * (size_t)h;

    for (int y = 0; y < h; y++) {
        memcpy(sheet + (y0 + (size_t)y) * sw + x0, rgb + (size_t)y * (size_t)w * 3u,
               (size_t)w * 3u);
    }
}

static void
print_frame(const struct spin_opts *o, unsigned k, const struct rframe *f, double wall,
            int have_err, double max_err)
{
    const struct msg_frame_result *fr = &f->fr;
    uint64_t cycles = fr->cpu_instr + fr->link_instr;
    /* the model's frame is on the host; a device's CRC was asked (--fb-crc) or read back */
    int crc_known = o->model || o->so.want_fb_crc || f->fb != NULL;

    if (o->json) {
        printf("{\"frame\": %u, ", k);
        if (o->model) { /* the host model counts no instructions */
            printf("\"device_cycles\": null, \"cpu_instr\": null, ");
        } else {
            printf("\"device_cycles\": %llu, \"cpu_instr\": %llu, ", (unsigned long long)cycles,
                   (unsigned long long)fr->cpu_instr);
        }
        printf("\"rast_cycles\": %llu, \"link_bytes\": %llu, \"fb_crc\": ",
               (unsigned long long)fr->rast_cycles, (unsigned long long)f->link_bytes);
        if (crc_known) {
            printf("\"%08lx\", \"max_err\": ", (unsigned long)fr->fb_crc);
        } else {
            printf("null, \"max_err\": ");
        }
        if (have_err) {
            printf("%.3f", max_err);
        } else {
            printf("null");
        }
        printf(", \"records\": %lu, \"tris_drawn\": %lu, \"wall_s\": %.4f}\n",
               (unsigned long)fr->tri_count, (unsigned long)fr->tris_drawn, wall);
        return;
    }
    printf("frame %3u: ", k);
    if (o->model) {
        printf("host model, ");
    } else {
        printf("%llu device cycles (%.1f fps at 100 MHz, %.1f at 50 MHz), ",
               (unsigned long long)cycles, cycles ? CLOCK_ARTY_HZ / (double)cycles : 0.0,
               cycles ? CLOCK_ULX3S_HZ / (double)cycles : 0.0);
    }
    printf("%.1f wall fps, %llu link bytes, %lu records", wall > 0 ? 1.0 / wall : 0.0,
           (unsigned long long)f->link_bytes, (unsigned long)fr->tri_count);
    if (crc_known) {
        printf(", fb crc %08lx", (unsigned long)fr->fb_crc);
    }
    if (have_err) {
        printf(", max err %.2f", max_err);
    }
    printf("\n");
}

/* One frame: drawn, read back or rendered, written, printed. */
static int
spin_frame(const struct spin_opts *o, const struct mesh *m, const struct rmesh *q,
           struct rsession *rs, unsigned k, uint32_t frame_id, uint8_t *sheet, unsigned cols,
           double *wall_sum, uint64_t *cycles_sum)
{
    struct view_opts v = o->view;
    struct view_camera vc;
    struct msg_draw d;
    struct rframe f;
    uint8_t *rgb = NULL;
    double t0, wall, max_err = 0.0;
    int rc, have_img;

    if (!v.have_rotate) {
        memcpy(v.rotate, m->view_rotate, sizeof(v.rotate));
        v.have_rotate = 1;
    }
    v.rotate[1] += o->step * k;
    rc = view_camera(m, &v, &vc);
    if (rc) {
        return rc;
    }
    rmesh_draw(q, &vc, frame_id, &d);
    t0 = tool_now_s();
    rc = o->model ? retained_model_frame(q, &d, &f)
                  : retained_frame(rs, &d, o->out_dir != NULL, &f);
    wall = tool_now_s() - t0;
    have_img = rc == 0 && f.fb != NULL;
    if (have_img) {
        rgb = tool_calloc((size_t)f.fb_w * (size_t)f.fb_h, 3);
        rc = fb_to_rgb(f.fb, f.fb_len, f.fb_w, f.fb_h, f.fb_bpp, f.fb_format, rgb);
    }
    if (rc == 0 && have_img) {
        rc = frame_error(m, &v, o, rgb, f.fb_w, f.fb_h, &max_err);
    }
    if (rc == 0 && have_img && o->out_dir) {
        char path[4096];

        snprintf(path, sizeof(path), "%s/frame-%03u.png", o->out_dir, k);
        rc = write_png(path, rgb, f.fb_w, f.fb_h);
        if (k < SPIN_SHEET_MAX && f.fb_w == o->view.width && f.fb_h == o->view.height) {
            sheet_put(sheet, cols, rgb, f.fb_w, f.fb_h, k);
        }
    }
    if (rc == 0) {
        print_frame(o, k, &f, wall, have_img, max_err);
        fflush(stdout);
        *wall_sum += wall;
        *cycles_sum += f.fr.cpu_instr + f.fr.link_instr;
    }
    free(rgb);
    rframe_free(&f);
    return rc;
}

int
spin_run(const struct spin_opts *o)
{
    struct mesh m;
    struct rmesh q;
    struct session ss;
    struct rsession rs;
    struct port p;
    uint8_t *sheet = NULL;
    unsigned cols = 1, shown = o->frames < SPIN_SHEET_MAX ? o->frames : SPIN_SHEET_MAX, k;
    uint32_t frame_id = (uint32_t)time(NULL) << 8;
    double wall = 0.0, wall0 = 0.0, t_up = 0.0;
    uint64_t cycles = 0;
    int rc, open = 0;

    if (o->out_dir && mkdir(o->out_dir, 0777) != 0 && errno != EEXIST) {
        return tool_error(EXIT_OUTPUT, "%s: cannot create the directory: %s", o->out_dir,
                          strerror(errno));
    }
    rc = mesh_load_opts(o->scene, &o->mo, &m);
    if (rc) {
        return rc;
    }
    rc = rmesh_build(&q, &m, &o->light, o->method, o->brdf, o->view.width, o->view.height, 0);
    if (rc == 0 && !o->model) {
        rc = port_open(o->port, &o->po, &p);
        if (rc == 0) {
            rc = session_open(&ss, &p, &o->so);
            open = rc == 0 ? 2 : 1;
        }
        if (rc == 0 && !(ss.caps.features & MSG_FEAT_MESH)) {
            rc = tool_error(EXIT_DEVICE, "%s: the device does not keep meshes (no FEATURES bit "
                            "0x08, TRILINK %u.%u); `tristream render` streams to it",
                            o->port, ss.caps.major, ss.caps.minor);
        }
        if (rc == 0 && (o->view.width > ss.caps.fb_w || o->view.height > ss.caps.fb_h)) {
            rc = tool_error(EXIT_USAGE, "the frame is %dx%d, the device's framebuffer %ux%u",
                            o->view.width, o->view.height, ss.caps.fb_w, ss.caps.fb_h);
        }
        retained_open(&rs, &ss, &q);
    }
    if (rc == 0 && o->out_dir) {
        while (cols * cols < shown) {
            cols++;
        }
        sheet = tool_calloc((size_t)cols * (size_t)o->view.width * 3u,
                            (size_t)((shown + cols - 1) / cols) * (size_t)o->view.height);
    }
    for (k = 0; rc == 0 && k < o->frames; k++) {
        double t0 = tool_now_s();

        rc = spin_frame(o, &m, &q, &rs, k, frame_id + k, sheet, cols, &wall, &cycles);
        if (k == 0) {
            t_up = tool_now_s() - t0; /* the first frame carries the upload */
            wall0 = wall;
        }
    }
    if (rc == 0 && o->out_dir) {
        char path[4096];

        snprintf(path, sizeof(path), "%s/contact.png", o->out_dir);
        rc = write_png(path, sheet, (int)cols * o->view.width,
                       (int)((shown + cols - 1) / cols) * o->view.height);
    }
    if (rc == 0 && !o->json) {
        printf("spin     %s: %u frames of %lu triangles, %lu vertices; upload %lu bytes",
               o->scene, o->frames, (unsigned long)q.vx.ntri, (unsigned long)q.vx.nvert,
               (unsigned long)q.lay.total);
        if (!o->model) {
            printf(" (%llu sent, %u resumed) with the first frame in %.2f s; %u device resets, "
                   "%u reconnects; mean %.0f device cycles a frame = %.1f fps at 100 MHz",
                   (unsigned long long)rs.upload_bytes, rs.resumed, t_up, rs.st.device_resets,
                   rs.st.reconnects, o->frames ? (double)cycles / o->frames : 0.0,
                   cycles ? CLOCK_ARTY_HZ * o->frames / (double)cycles : 0.0);
        }
        if (o->frames > 1 && wall > wall0) {
            printf("; %.1f wall fps after the first frame\n", (o->frames - 1) / (wall - wall0));
        } else {
            printf("; %.1f wall fps\n", wall > 0 ? o->frames / wall : 0.0);
        }
    }
    if (open == 2) {
        session_close(&ss);
    }
    if (open >= 1) {
        port_close(&p);
    }
    free(sheet);
    rmesh_free(&q);
    mesh_free(&m);
    return rc;
}
