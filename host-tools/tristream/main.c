/*
 * host-tools/tristream/main.c - the command line of tristream: `render`, `ref`, `info`,
 * `ports` and the help texts. Parses options, loads the scene, and hands the work to the
 * modules (view, stream, session, devmodel, host-tools/ref); prints the summary.
 *
 * The commands, options and exit codes are an interface (docs/DESIGN.md section 10; README.md).
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/app/scene.h"
#include "firmware/shade/shade.h"
#include "host-tools/ref/metrics.h"
#include "host-tools/ref/png_io.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/devmodel.h"
#include "host-tools/tristream/fb.h"
#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/port.h"
#include "host-tools/tristream/ports.h"
#include "host-tools/tristream/progress.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/retained.h"
#include "host-tools/tristream/session.h"
#include "host-tools/tristream/spin.h"
#include "host-tools/tristream/stream.h"
#include "host-tools/tristream/text.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/trifile.h"
#include "host-tools/tristream/view.h"

struct opts {
    const char *scene, *port, *out, *ref, *diff, *firmware, *runner;
    int model, json, verbose, size_given;
    uint64_t given; /* GIVEN(OPT_*) of every option on the command line */
    int method, brdf;
    int keep_normals, send_all, color_given, immediate, retained;
    unsigned frames;     /* spin */
    double step;         /* spin, degrees */
    const char *out_dir; /* spin */
    int readback, fb_crc; /* READBACK_*, --fb-crc */
    double max_err;
    unsigned timeout_s, window;
    struct view_opts view;
    struct screen_light light;
};

/* --readback: which frames a command reads back (render draws one: every = last). */
enum { READBACK_LAST, READBACK_EVERY, READBACK_NONE };

static const char usage_main[] =
    "usage: tristream COMMAND [options]   (tristream COMMAND --help for details)\n"
    "\n"
    "commands:\n"
    "  render SCENE --port PORT --out F.png   stream SCENE to a device, read the frame back\n"
    "  render SCENE --model --out F.png       render with the firmware's code on the host\n"
    "  spin MESH (--port PORT | --model)       upload MESH once, then turn it a step a frame\n"
    "  ref SCENE --out F.png                  the double-precision reference image\n"
    "  info --port PORT                       the device's capabilities and link counters\n"
    "  ports                                  serial ports with their USB ids\n"
    "\n"
    "SCENE: a mesh file (OBJ, PLY, STL, glTF, Collada, ... through assimp), a .tri raw\n"
    "  triangle list, or a generated shape: sphere[:N] (N segments, default 32) or\n"
    "  torus[:N] (default 48).\n"
    "PORT: tcp:HOST:PORT | serial:DEVICE[@BAUD] (opened at 115200, the boot rate, then switched\n"
    "      to BAUD when the device offers it) | qemu\n"
    "\n"
    "exit codes: 0 ok, 1 internal error, 2 usage, 3 bad input scene, 4 cannot write output,\n"
    "  5 link/device unreachable or silent, 6 device refused or failed, 7 result mismatch\n";

static const char usage_render[] =
    "usage: tristream render SCENE (--port PORT | --model) [--out F.png] [options]\n"
    "       tristream ref SCENE --out F.png [options]\n"
    "\n"
    "output:\n"
    "  --out F.png          the frame (render) or the reference (ref)\n"
    "  --ref REF.png        also write the host reference image (render)\n"
    "  --diff DIFF.png      also write |frame - reference| x 8 (render)\n"
    "  --max-err E          exit 7 if the max error against the reference exceeds E levels\n"
    "  --readback last|every|none  read the frame back (default last; render draws one\n"
    "                       frame, so every = last). none: only FRAME_RESULT's figures, no\n"
    "                       PNG, no error metrics (--out, --diff and --max-err refused).\n"
    "                       A TRILINK 1.1 device sends only the rectangle the frame drew,\n"
    "                       coded (READBACK_RLE); a 1.0 device the whole framebuffer\n"
    "  --fb-crc             ask the device for the framebuffer CRC-32C and check the\n"
    "                       readback against it (about 10 device instructions a framebuffer\n"
    "                       byte, counted in cpu_instr; a 1.0 device always sends it)\n"
    "  --json               one JSON summary on stdout instead of the text summary (an\n"
    "                       infinite PSNR, a perfect match, is null)\n"
    "device:\n"
    "  --port PORT          tcp:HOST:PORT, serial:DEVICE[@BAUD] or qemu\n"
    "  --model              no device: firmware kernels + rasterizer model on the host\n"
    "  --firmware ELF       image for --port qemu (default build/qemu-virt/firmware.elf)\n"
    "  --runner SCRIPT      QEMU runner for --port qemu (default boards/qemu-virt/run)\n"
    "  --timeout S          give up after S s without an answer (default 20)\n"
    "  --window N           reliable messages in flight at most (default 3, <= the device's\n"
    "                       credit)\n"
    "  -v, --verbose        log link events on stderr\n"
    "  --retained           send a mesh to a device that keeps meshes (FEATURES 0x08) and\n"
    "                       to --model as a retained mesh: uploaded, then one DRAW (a v1.0\n"
    "                       device, .tri scenes and --no-cull are streamed). Not the default\n"
    "                       yet: on 3 of the test models its frames differ from the streamed\n"
    "                       ones by more than a level (README.md, known gaps)\n"
    "  --immediate          stream the frame's triangles (the default)\n"
    "  --send-all           also send the triangles that own no pixel of the frame (by\n"
    "                       default the firmware's code on the host finds and drops them;\n"
    "                       the frame stays bit-identical)\n"
    "shading (docs/DESIGN.md section 7):\n"
    "  --shading METHOD     vertex flat gouraud gouraud-sw highlight phong bishop-weimer\n"
    "                       segments bisection slerp adaptive (default adaptive)\n"
    "  --brdf B             exact table cosk schlick schlick-mod poly2 poly3 lyon (default table)\n"
    "  --light LX,LY,LZ     direction toward the light, screen axes x right, y down, z away\n"
    "                       from the viewer; normalized (default -1,-1,-2); not straight\n"
    "                       behind the scene ((0,0,+z) once rounded to the wire's Q1.14)\n"
    "  --material KA,KD,KS,N  coefficients in [0, 2], shininess in [1, 1000]\n"
    "                       (default 0.1,0.7,0.5,32)\n"
    "  --color R,G,B        material colour 0-255 (default 200,150,90); without it a mesh's\n"
    "                       own colours are used (materials' diffuse colours, vertex colours\n"
    "                       averaged per face; at most 16 materials; textures not sampled)\n"
    "  --keep-normals       keep a mesh's normals even where they point against the winding\n"
    "                       (default: such meshes get their normals flipped, with a note)\n"
    "view (meshes and shapes; .tri files are already in screen space):\n"
    "  --width W --height H framebuffer size (default 320x240, or the .tri `size` line);\n"
    "                       render: at most the device's framebuffer, which the handshake\n"
    "                       reports (640x480 on every board and --model; see `info`),\n"
    "                       checked before streaming; ref: at most 1536x1536\n"
    "  --fov DEG            vertical field of view (default 40)\n"
    "  --rotate RX,RY,RZ    model rotation in degrees about x, then y, then z (default 0,0,0;\n"
    "                       torus 60,0,0)\n"
    "  --eye X,Y,Z --target X,Y,Z --up X,Y,Z   look-at camera (default: looking along -z,\n"
    "                       up +y, the mesh's projection fitted to the frame; UP not zero)\n"
    "  --no-cull            keep back faces\n";

static const char usage_spin[] =
    "usage: tristream spin MESH [--frames N] [--step DEG] (--port PORT | --model)\n"
    "                      [--out-dir DIR] [--json] [render's device, shading and view options]\n"
    "  upload MESH once to a device that keeps meshes (FEATURES 0x08) and draw it N times\n"
    "  (default 36), turned DEG degrees (default 10) about the vertical axis a frame; the\n"
    "  camera is fitted to the mesh's bounding sphere, so it stays in view. --model: the same\n"
    "  fixed-point vertex stage and renderer on the host (framebuffers bit-identical).\n"
    "  Prints a line a frame (device cycles and frames/s at 100 and 50 MHz, wall frames/s,\n"
    "  link bytes, framebuffer CRC) or with --json one object a frame with the keys frame,\n"
    "  device_cycles, cpu_instr (null with --model), rast_cycles, link_bytes, fb_crc, max_err\n"
    "  (null when the frame was not read back), records, tris_drawn, wall_s. fb_crc is the\n"
    "  device's with --fb-crc, else that of the frame read back, else null (not known).\n"
    "  --out-dir DIR        read every frame back: DIR/frame-NNN.png and DIR/contact.png\n"
    "  --fb-crc             the device computes each framebuffer's CRC-32C (about 3 M cycles\n"
    "                       a 320x240 frame, counted in device_cycles) and a readback is\n"
    "                       checked against it\n";

static const char usage_info[] =
    "usage: tristream info --port PORT [--json] [--timeout S] [--firmware ELF] [--runner SCRIPT]\n"
    "                      [--window N] [-v]\n"
    "  handshake with the device and print its capabilities and link counters\n";

static const char usage_ports[] =
    "usage: tristream ports [--json]\n"
    "  list serial ports (libserialport) with USB vendor:product and description; ptys are\n"
    "  not listed but can be used as serial:/dev/pts/N\n";

enum {
    OPT_PORT = 256, OPT_MODEL, OPT_OUT, OPT_REF, OPT_DIFF, OPT_JSON, OPT_SHADING, OPT_BRDF,
    OPT_WIDTH, OPT_HEIGHT, OPT_LIGHT, OPT_MATERIAL, OPT_COLOR, OPT_FOV, OPT_ROTATE, OPT_EYE,
    OPT_TARGET, OPT_UP, OPT_NOCULL, OPT_FIRMWARE, OPT_RUNNER, OPT_TIMEOUT, OPT_MAXERR, OPT_WINDOW,
    OPT_KEEP_NORMALS, OPT_SEND_ALL, OPT_READBACK, OPT_FB_CRC, OPT_IMMEDIATE, OPT_RETAINED,
    OPT_FRAMES, OPT_STEP, OPT_OUT_DIR,
    OPT_HELP
};
#define GIVEN(opt) ((uint64_t)1 << ((opt) - OPT_PORT))
_Static_assert(OPT_HELP - OPT_PORT < 64, "struct opts.given holds one bit per option");

static const struct option longopts[] = {
    {"port", required_argument, 0, OPT_PORT},     {"model", no_argument, 0, OPT_MODEL},
    {"out", required_argument, 0, OPT_OUT},       {"ref", required_argument, 0, OPT_REF},
    {"diff", required_argument, 0, OPT_DIFF},     {"json", no_argument, 0, OPT_JSON},
    {"shading", required_argument, 0, OPT_SHADING}, {"brdf", required_argument, 0, OPT_BRDF},
    {"width", required_argument, 0, OPT_WIDTH},   {"height", required_argument, 0, OPT_HEIGHT},
    {"light", required_argument, 0, OPT_LIGHT},   {"material", required_argument, 0, OPT_MATERIAL},
    {"color", required_argument, 0, OPT_COLOR},   {"fov", required_argument, 0, OPT_FOV},
    {"rotate", required_argument, 0, OPT_ROTATE}, {"eye", required_argument, 0, OPT_EYE},
    {"target", required_argument, 0, OPT_TARGET}, {"up", required_argument, 0, OPT_UP},
    {"no-cull", no_argument, 0, OPT_NOCULL},      {"firmware", required_argument, 0, OPT_FIRMWARE},
    {"runner", required_argument, 0, OPT_RUNNER}, {"timeout", required_argument, 0, OPT_TIMEOUT},
    {"max-err", required_argument, 0, OPT_MAXERR}, {"verbose", no_argument, 0, 'v'},
    {"window", required_argument, 0, OPT_WINDOW},
    {"keep-normals", no_argument, 0, OPT_KEEP_NORMALS},
    {"send-all", no_argument, 0, OPT_SEND_ALL},
    {"readback", required_argument, 0, OPT_READBACK}, {"fb-crc", no_argument, 0, OPT_FB_CRC},
    {"immediate", no_argument, 0, OPT_IMMEDIATE}, {"retained", no_argument, 0, OPT_RETAINED},
    {"frames", required_argument, 0, OPT_FRAMES},
    {"step", required_argument, 0, OPT_STEP},     {"out-dir", required_argument, 0, OPT_OUT_DIR},
    {"help", no_argument, 0, OPT_HELP},           {0, 0, 0, 0},
};

/* "a,b,c": exactly N finite numbers. */
static int
parse_list(const char *opt, const char *s, double *v, int n)
{
    const char *p = s;
    char *end;
    int i;

    for (i = 0; i < n; i++) {
        errno = 0;
        v[i] = strtod(p, &end);
        if (end == p || errno || !isfinite(v[i]) || (i < n - 1 && *end != ',') ||
            (i == n - 1 && *end != '\0')) {
            return tool_error(EXIT_USAGE, "--%s %s: expected %d comma-separated numbers", opt,
                              s, n);
        }
        p = end + 1;
    }
    return 0;
}

static int
parse_dim(const char *opt, const char *s, int *out)
{
    double v;
    int rc = parse_list(opt, s, &v, 1);

    if (rc) {
        return rc;
    }
    if (v != floor(v) || v < 1 || v > SCREEN_MAX_DIM) {
        return tool_error(EXIT_USAGE, "--%s %s: expected a whole number in 1..%d", opt, s,
                          SCREEN_MAX_DIM);
    }
    *out = (int)v;
    return 0;
}

static int
parse_opt(struct opts *o, int c, const char *arg)
{
    double v[4];
    int rc = 0, i;

    switch (c) {
    case OPT_PORT:
        o->port = arg;
        break;
    case OPT_MODEL:
        o->model = 1;
        break;
    case OPT_OUT:
        o->out = arg;
        break;
    case OPT_REF:
        o->ref = arg;
        break;
    case OPT_DIFF:
        o->diff = arg;
        break;
    case OPT_JSON:
        o->json = 1;
        break;
    case OPT_FIRMWARE:
        o->firmware = arg;
        break;
    case OPT_RUNNER:
        o->runner = arg;
        break;
    case 'v':
        o->verbose++;
        break;
    case OPT_NOCULL:
        o->view.cull = 0;
        break;
    case OPT_KEEP_NORMALS:
        o->keep_normals = 1;
        break;
    case OPT_SEND_ALL:
        o->send_all = 1;
        break;
    case OPT_FB_CRC:
        o->fb_crc = 1;
        break;
    case OPT_READBACK:
        if (strcmp(arg, "last") == 0) {
            o->readback = READBACK_LAST;
        } else if (strcmp(arg, "every") == 0) {
            o->readback = READBACK_EVERY;
        } else if (strcmp(arg, "none") == 0) {
            o->readback = READBACK_NONE;
        } else {
            return tool_error(EXIT_USAGE, "--readback %s: expected last, every or none", arg);
        }
        break;
    case OPT_IMMEDIATE:
        o->immediate = 1;
        break;
    case OPT_RETAINED:
        o->retained = 1;
        break;
    case OPT_OUT_DIR:
        o->out_dir = arg;
        break;
    case OPT_FRAMES:
        rc = parse_list("frames", arg, v, 1);
        if (rc == 0 && (v[0] < 1 || v[0] > 100000 || v[0] != floor(v[0]))) {
            rc = tool_error(EXIT_USAGE, "--frames %s: expected 1..100000", arg);
        }
        o->frames = (unsigned)v[0];
        return rc;
    case OPT_STEP:
        rc = parse_list("step", arg, &o->step, 1);
        if (rc == 0 && fabs(o->step) > 360) {
            rc = tool_error(EXIT_USAGE, "--step %s: expected -360..360 degrees", arg);
        }
        return rc;
    case OPT_SHADING:
        o->method = shade_method_from_name(arg);
        if (o->method < 0) {
            return tool_error(EXIT_USAGE, "--shading %s: unknown method (see --help)", arg);
        }
        break;
    case OPT_BRDF:
        o->brdf = shade_brdf_from_name(arg);
        if (o->brdf < 0) {
            return tool_error(EXIT_USAGE, "--brdf %s: unknown specular function (see --help)",
                              arg);
        }
        break;
    case OPT_WIDTH:
        o->size_given = 1;
        return parse_dim("width", arg, &o->view.width);
    case OPT_HEIGHT:
        o->size_given = 1;
        return parse_dim("height", arg, &o->view.height);
    case OPT_TIMEOUT:
        rc = parse_list("timeout", arg, v, 1);
        if (rc == 0 && (v[0] < 1 || v[0] > 3600)) {
            rc = tool_error(EXIT_USAGE, "--timeout %s: expected 1..3600 seconds", arg);
        }
        o->timeout_s = (unsigned)v[0];
        return rc;
    case OPT_WINDOW:
        rc = parse_list("window", arg, v, 1);
        if (rc == 0 && (v[0] < 1 || v[0] > LINK_MAX_SLOTS || v[0] != floor(v[0]))) {
            rc = tool_error(EXIT_USAGE, "--window %s: expected 1..%u messages", arg,
                            LINK_MAX_SLOTS);
        }
        o->window = (unsigned)v[0];
        return rc;
    case OPT_MAXERR:
        rc = parse_list("max-err", arg, &o->max_err, 1);
        if (rc == 0 && o->max_err < 0) {
            rc = tool_error(EXIT_USAGE, "--max-err %s: expected a level >= 0", arg);
        }
        return rc;
    case OPT_LIGHT:
        rc = parse_list("light", arg, v, 3);
        if (rc == 0) {
            double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            struct msg_light q;

            for (i = 0; i < 3; i++) {
                o->light.dir[i] = l > 0 ? v[i] / l : 0.0;
            }
            /* The device's rule on the light as the device receives it (Q1.14). */
            quant_light(&o->light, &q);
            if (!(l > 0) || !scene_light_usable(q.dir)) {
                return tool_error(EXIT_USAGE, "--light %s: need a non-zero direction that is "
                                  "not straight behind the scene (0,0,+z); this one is (%d, %d, "
                                  "%d) / 16384 on the wire", arg, q.dir[0], q.dir[1], q.dir[2]);
            }
        }
        return rc;
    case OPT_MATERIAL:
        rc = parse_list("material", arg, v, 4);
        if (rc == 0) {
            if (v[0] < 0 || v[0] > 2 || v[1] < 0 || v[1] > 2 || v[2] < 0 || v[2] > 2 ||
                v[3] < 1 || v[3] > 1000) {
                return tool_error(EXIT_USAGE, "--material %s: need ka, kd, ks in [0, 2] and "
                                  "n in [1, 1000]", arg);
            }
            o->light.ka = v[0];
            o->light.kd = v[1];
            o->light.ks = v[2];
            o->light.shininess = v[3];
        }
        return rc;
    case OPT_COLOR:
        o->color_given = 1;
        rc = parse_list("color", arg, v, 3);
        for (i = 0; rc == 0 && i < 3; i++) {
            if (v[i] < 0 || v[i] > 255) {
                return tool_error(EXIT_USAGE, "--color %s: components must be 0-255", arg);
            }
            o->light.color[i] = v[i];
        }
        return rc;
    case OPT_FOV:
        rc = parse_list("fov", arg, &o->view.fov_deg, 1);
        if (rc == 0 && (o->view.fov_deg < 1 || o->view.fov_deg > 170)) {
            rc = tool_error(EXIT_USAGE, "--fov %s: expected 1..170 degrees", arg);
        }
        return rc;
    case OPT_ROTATE:
        o->view.have_rotate = 1;
        return parse_list("rotate", arg, o->view.rotate, 3);
    case OPT_EYE:
        o->view.have_eye = 1;
        return parse_list("eye", arg, o->view.eye, 3);
    case OPT_TARGET:
        o->view.have_target = 1;
        return parse_list("target", arg, o->view.target, 3);
    case OPT_UP:
        rc = parse_list("up", arg, o->view.up, 3);
        if (rc == 0 && o->view.up[0] == 0 && o->view.up[1] == 0 && o->view.up[2] == 0) {
            rc = tool_error(EXIT_USAGE, "--up %s: the up direction must not be zero", arg);
        }
        return rc;
    default:
        return EXIT_USAGE;
    }
    return 0;
}

/* Parses argv (after the command word). Returns 0, EXIT_USAGE, or -1 for --help. */
static int
parse_args(int argc, char **argv, struct opts *o)
{
    int c, rc;

    memset(o, 0, sizeof(*o));
    view_opts_default(&o->view);
    screen_light_default(&o->light);
    o->method = SHADE_ADAPTIVE;
    o->brdf = SHADE_BRDF_TABLE;
    o->max_err = -1;
    o->frames = SPIN_DEFAULT_FRAMES;
    o->step = SPIN_DEFAULT_STEP;
    optind = 1;
    opterr = 0;
    for (;;) {
        c = getopt_long(argc, argv, "+v", longopts, NULL);
        if (c == -1) {
            /* A positional argument (the scene) may sit between options. */
            if (optind >= argc) {
                break;
            }
            if (o->scene) {
                return tool_error(EXIT_USAGE, "unexpected argument '%s'", argv[optind]);
            }
            o->scene = argv[optind++];
            continue;
        }
        if (c == OPT_HELP) {
            return -1;
        }
        if (c == '?') {
            return tool_error(EXIT_USAGE, "unknown or incomplete option '%s' (see --help)",
                              argv[optind - 1]);
        }
        if (c >= OPT_PORT && c < OPT_HELP) {
            o->given |= GIVEN(c);
        }
        rc = parse_opt(o, c, optarg);
        if (rc) {
            return rc;
        }
    }
    return 0;
}

/* Refuses any option given that COMMAND does not use (rather than ignore it silently). */
static int
refuse_options(const char *command, const struct opts *o, uint64_t allowed)
{
    const struct option *lo;

    for (lo = longopts; lo->name; lo++) {
        if (lo->val >= OPT_PORT && lo->val < OPT_HELP && (o->given & GIVEN(lo->val)) &&
            !(allowed & GIVEN(lo->val))) {
            return tool_error(EXIT_USAGE, "%s: --%s does not apply to this command (see "
                              "tristream %s --help)", command, lo->name, command);
        }
    }
    return 0;
}

/* Every output path is checked before the scene is loaded and streamed: a frame that takes
 * minutes must not be lost to a typo in --out. */
static int
check_outputs(const struct opts *o)
{
    const char *paths[3] = {o->out, o->ref, o->diff};
    int i, rc;

    for (i = 0; i < 3; i++) {
        if (paths[i] && (rc = ref_png_probe(paths[i])) != 0) {
            return tool_error(EXIT_OUTPUT, "%s: cannot write the PNG: %s", paths[i],
                              strerror(-rc));
        }
    }
    return 0;
}

/* The frame must fit the framebuffer the device (or the model) has, known before streaming. */
static int
check_frame_size(const struct stream *f, unsigned max_w, unsigned max_h, const char *device)
{
    if (max_w == 0 || max_h == 0 || ((unsigned)f->width <= max_w && (unsigned)f->height <= max_h)) {
        return 0; /* a device without LIMITS says nothing: its FRAME_RESULT is checked */
    }
    return tool_error(EXIT_USAGE, "the frame is %dx%d, but %s's framebuffer holds at most %ux%u "
                      "(--width/--height or the .tri size line; ref renders up to %d)",
                      f->width, f->height, device, max_w, max_h, SCREEN_MAX_DIM);
}

/* The scene in screen space; a mesh is also kept in *keep when keep is not NULL (then
 * keep->nvert > 0; the caller mesh_free()s it). */
static int
load_scene(const struct opts *o, struct screen *s, struct mesh *keep)
{
    struct mesh_opts mo = {o->keep_normals, o->color_given}; /* --color overrides the file */
    struct mesh m;
    int rc;

    if (trifile_match(o->scene)) {
        return trifile_load(o->scene, o->view.width, o->view.height, o->size_given, s);
    }
    rc = mesh_load_opts(o->scene, &mo, &m);
    if (rc) {
        return rc;
    }

    rc = view_project(&m, &o->view, s);
    if (keep != NULL && rc == 0) {
        *keep = m;
    } else {
        mesh_free(&m);
    }
    return rc;
}

static int
write_png(const char *path, const uint8_t *rgb, int w, int h)
{
    int rc = ref_png_write(path, rgb, w, h);

    if (rc) {
        return tool_error(EXIT_OUTPUT, "%s: cannot write the PNG: %s", path, strerror(-rc));
    }
    return 0;
}

static int
render_ref(const struct stream *f, struct ref_image *img)
{
    struct ref_scene rs;
    int rc;

    stream_ref_scene(f, &rs);
    memset(img, 0, sizeof(*img));
    rc = ref_render(&rs, img);
    stream_ref_scene_free(&rs);
    if (rc) {
        return tool_error(EXIT_INTERNAL, "reference renderer refused the scene: %s",
                          strerror(-rc));
    }
    return 0;
}

/* The frame to send: F without the triangles that own no pixel (devmodel_prune) unless
 * --send-all, or F itself. Returns the stream (KEPT or F). */
static const struct stream *
frame_to_send(const struct opts *o, const struct stream *f, struct stream *kept)
{
    uint32_t crc;

    if (o->send_all || f->ntri == 0) {
        return f;
    }
    if (devmodel_prune(f, kept, &crc) != 0) {
        fprintf(stderr, "tristream: sending all %zu triangles\n", f->ntri);
        return f;
    }
    return kept;
}

/* How the frame came back: "rle" (READBACK_RLE, v1.1), "full" (READBACK_DATA), "none". */
static const char *
readback_kind(const struct opts *o, const struct session_result *r)
{
    return o->readback == READBACK_NONE ? "none" : r->readback_rle ? "rle" : "full";
}

/* How the frame went to the device: streamed (tx, hidden), or retained (frame_bytes, the
 * DRAW's; 0 for streamed). */
static void
print_summary(const struct opts *o, const struct screen *s, const struct stream *tx,
              size_t hidden, const struct session_result *r, const struct ref_metrics *m,
              int retained, uint64_t frame_bytes)
{
    const struct msg_frame_result *fr = &r->fr;
    double px = (double)fr->fb_w * fr->fb_h;
    double tps = r->seconds > 0 ? tx->ntri / r->seconds : 0.0;

    if (o->json) {
        fputs("{\"scene\": ", stdout);
        text_json_string(stdout, o->scene);
        fputs(", \"port\": ", stdout);
        text_json_string(stdout, o->model ? "model" : o->port);
        printf(", \"mode\": \"%s\", \"frame_link_bytes\": %llu", retained ? "retained" : "immediate",
               (unsigned long long)frame_bytes);
        printf(", \"method\": \"%s\", \"brdf\": \"%s\", "
               "\"width\": %d, \"height\": %d, \"source_triangles\": %zu, \"culled\": %zu, "
               "\"clipped_away\": %zu, \"clip_split\": %zu, \"hidden_dropped\": %zu, "
               "\"triangles\": %zu, \"stream_wire_bytes\": %zu, "
               "\"tris_drawn\": %lu, \"rast_pixels\": %lu, \"cpu_instr\": %llu, "
               "\"link_instr\": %llu, \"cpu_instr_per_px\": %.3f, \"rast_cycles\": %llu, "
               "\"stream_crc\": \"%08lx\", \"fb_crc\": \"%08lx\", \"seconds\": %.4f, "
               "\"readback_seconds\": %.4f, \"tris_per_s\": %.1f, \"retransmissions\": %lu, "
               "\"device_resets\": %lu, \"replays\": %lu, \"mismatches\": %lu, "
               "\"device_errors\": %lu, \"reconnects\": %lu, \"rto_expiries\": %lu, "
               "\"fast_retransmissions\": %lu, \"spurious_retransmissions\": %lu, "
               "\"link_lost\": %lu, \"rto_ms\": %.3f, \"srtt_ms\": %.3f, ",
               shade_method_name(o->method),
               shade_brdf_name(o->brdf), fr->fb_w, fr->fb_h, s->src_tris, s->culled,
               s->clipped_away, s->clip_split, hidden, tx->ntri, stream_wire_bytes(tx),
               (unsigned long)fr->tris_drawn,
               (unsigned long)fr->rast_pixels, (unsigned long long)fr->cpu_instr,
               (unsigned long long)fr->link_instr, px > 0 ? fr->cpu_instr / px : 0.0,
               (unsigned long long)fr->rast_cycles, (unsigned long)fr->stream_crc,
               (unsigned long)fr->fb_crc, r->seconds, r->readback_seconds, tps,
               (unsigned long)r->retx, (unsigned long)r->device_resets,
               (unsigned long)r->replays, (unsigned long)r->mismatches,
               (unsigned long)r->errors, (unsigned long)r->reconnects,
               (unsigned long)r->rto_expiries, (unsigned long)r->fast_retx,
               (unsigned long)r->spurious_retx, (unsigned long)r->link_lost, r->rto_us / 1000.0,
               r->srtt_us / 1000.0);
        printf("\"readback\": \"%s\", \"readback_bytes\": %zu, \"fb_crc_checked\": %s, "
               "\"metrics\": ", readback_kind(o, r), r->readback_bytes,
               r->fb_crc_checked ? "true" : "false");
        if (m != NULL) {
            ref_metrics_fprint_json(stdout, m);
        } else {
            fputs("null", stdout);
        }
        printf("}\n");
        return;
    }
    if (retained) {
        printf("retained %s: the mesh uploaded, then one DRAW: %lu records drawn, %llu link "
               "bytes for the frame (upload and readback excluded)\n",
               o->scene, (unsigned long)r->fr.tri_count, (unsigned long long)frame_bytes);
    }
    printf("scene    %s: %zu triangles %s", o->scene, tx->ntri, retained ? "in view" : "sent");
    if (s->src_tris) {
        printf(" (of %zu: %zu back-facing or empty, %zu clipped away, %zu cut by clipping)",
               s->src_tris, s->culled, s->clipped_away, s->clip_split);
    }
    if (hidden) {
        printf("; %zu more own no pixel of the frame and were not sent (--send-all)", hidden);
    }
    printf("\nframe    %ux%u, %s/%s, %lu triangles drawn, %lu pixels written, ", fr->fb_w,
           fr->fb_h, shade_method_name(o->method), shade_brdf_name(o->brdf),
           (unsigned long)fr->tris_drawn, (unsigned long)fr->rast_pixels);
    if (r->fb != NULL || r->fb_crc_checked) {
        printf("fb crc %08lx\n", (unsigned long)fr->fb_crc);
    } else {
        printf("fb crc not known (nothing read back)\n");
    }
    if (o->model) {
        printf("device   host model (instruction counts are only meaningful under QEMU)\n");
    } else if (retained) {
        printf("link     %s: %.2f s for the upload, the frame and its readback, %lu "
               "retransmissions (%lu RTO expiries, %lu spurious), %lu device resets, %lu "
               "replays, %lu reconnects\n", o->port, r->seconds, (unsigned long)r->retx,
               (unsigned long)r->rto_expiries, (unsigned long)r->spurious_retx,
               (unsigned long)r->device_resets, (unsigned long)r->replays,
               (unsigned long)r->reconnects);
        printf("cpu      %llu instructions per frame (vertex stage and rendering), %.1f per "
               "framebuffer pixel\n", (unsigned long long)fr->cpu_instr,
               px > 0 ? fr->cpu_instr / px : 0.0);
    } else {
        printf("link     %s: %.2f s for the frame = %.0f triangles/s, readback %.2f s, "
               "%lu retransmissions (%lu RTO expiries, %lu spurious), %lu device resets, "
               "%lu replays, %lu reconnects\n",
               o->port, r->seconds, tps, r->readback_seconds, (unsigned long)r->retx,
               (unsigned long)r->rto_expiries, (unsigned long)r->spurious_retx,
               (unsigned long)r->device_resets, (unsigned long)r->replays,
               (unsigned long)r->reconnects);
        printf("cpu      %llu instructions per frame, %.1f per framebuffer pixel, %.1f per "
               "pixel written (link work excluded: %llu)\n",
               (unsigned long long)fr->cpu_instr, px > 0 ? fr->cpu_instr / px : 0.0,
               fr->rast_pixels ? (double)fr->cpu_instr / fr->rast_pixels : 0.0,
               (unsigned long long)fr->link_instr);
    }
    printf("raster   %llu rasterizer cycles\n", (unsigned long long)fr->rast_cycles);
    if (m == NULL) {
        printf("readback none (--readback none)\n");
        printf("error    not measured: no frame read back\n");
        return;
    }
    printf("readback %zu bytes (%s; the framebuffer is %zu)%s\n", r->readback_bytes,
           readback_kind(o, r), r->fb_len,
           r->fb_crc_checked ? ", equal to the device's framebuffer CRC" : "");
    printf("error    ");
    ref_metrics_fprint(stdout, m);
    printf("\n");
}

static int
cmd_render(const struct opts *o)
{
    struct screen s;
    struct stream f, kept;
    const struct stream *tx;
    struct session_result r;
    struct ref_image ref;
    struct ref_metrics m;
    struct mesh mesh;
    uint8_t *rgb = NULL;
    uint64_t frame_bytes = 0;
    int rc, retained;

    if (!o->scene) {
        return tool_error(EXIT_USAGE, "render: no SCENE given (see tristream render --help)");
    }
    rc = refuse_options("render", o, ~(GIVEN(OPT_FRAMES) | GIVEN(OPT_STEP) | GIVEN(OPT_OUT_DIR)));
    if (rc) {
        return rc;
    }
    if (!o->model == !o->port) {
        return tool_error(EXIT_USAGE, "render: give exactly one of --port PORT and --model");
    }
    if (o->readback == READBACK_NONE && (o->out || o->diff || o->max_err >= 0)) {
        return tool_error(EXIT_USAGE, "render: --readback none reads no frame back, so there "
                          "is nothing for --out, --diff or --max-err");
    }
    rc = check_outputs(o);
    if (rc) {
        return rc;
    }
    memset(&mesh, 0, sizeof(mesh));
    rc = load_scene(o, &s, &mesh);
    if (rc) {
        return rc;
    }
    stream_build(&f, &s, &o->light, o->method, o->brdf);
    memset(&kept, 0, sizeof(kept));
    memset(&r, 0, sizeof(r));
    memset(&ref, 0, sizeof(ref));
    if (o->model) {
        uint16_t max_w, max_h;
        uint8_t bpp, format;

        /* before the prune, which renders through the same model */
        frame_limits(&max_w, &max_h, &bpp, &format);
        rc = check_frame_size(&f, max_w, max_h, "the model");
    }
    retained = o->retained && !o->immediate && mesh.nvert > 0 && o->view.cull;
    tx = &f;
    if (rc == 0 && !retained) {
        tx = frame_to_send(o, &f, &kept);
    }
    if (rc) {
        /* refused above, before the prune */
    } else if (o->model && retained) {
        rc = retained_render(&mesh, &o->view, &o->light, o->method, o->brdf, NULL, &r,
                             &frame_bytes);
    } else if (o->model) {
        rc = devmodel_render(tx, &r);
        if (rc == 0 && o->readback != READBACK_NONE) {
            rc = devmodel_readback(&r);
        }
    } else {
        struct port_opts po = {o->firmware, o->runner, o->verbose};
        struct session_opts so = {o->verbose, !o->json && progress_wanted(), o->timeout_s,
                                  o->window, o->readback == READBACK_NONE, o->fb_crc};
        struct session ss;
        struct port p;

        rc = port_open(o->port, &po, &p);
        if (rc == 0) {
            rc = session_open(&ss, &p, &so);
            if (rc == 0) {
                rc = check_frame_size(&f, ss.caps.fb_w, ss.caps.fb_h, "the device");
                retained = retained && (ss.caps.features & MSG_FEAT_MESH);
                if (rc == 0 && retained) {
                    rc = retained_render(&mesh, &o->view, &o->light, o->method, o->brdf,
                                         &ss, &r, &frame_bytes);
                } else if (rc == 0) {
                    tx = frame_to_send(o, &f, &kept); /* a v1.0 device: stream */
                    rc = session_render(&ss, tx, &r);
                }
                session_close(&ss);
            }
            port_close(&p);
        }
    }
    if (rc == 0 && (r.fb_w != f.width || r.fb_h != f.height)) {
        rc = tool_error(EXIT_DEVICE, "the device rendered %dx%d, not the requested %dx%d",
                        r.fb_w, r.fb_h, f.width, f.height);
    }
    if (rc == 0 && o->readback != READBACK_NONE) {
        rgb = tool_calloc((size_t)r.fb_w * r.fb_h, 3);
        rc = fb_to_rgb(r.fb, r.fb_len, r.fb_w, r.fb_h, r.fb_bpp, r.fb_format, rgb);
    }
    if (rc == 0 && (rgb != NULL || o->ref)) {
        rc = render_ref(&f, &ref);
    }
    if (rc == 0 && rgb != NULL && ref_metrics_compute(&ref, rgb, r.fb_w, r.fb_h, NULL, &m) != 0) {
        rc = tool_error(EXIT_INTERNAL, "cannot compute the error metrics");
    }
    if (rc == 0 && o->out) {
        rc = write_png(o->out, rgb, r.fb_w, r.fb_h);
    }
    if (rc == 0 && o->ref) {
        rc = write_png(o->ref, ref.rgb, ref.width, ref.height);
    }
    if (rc == 0 && o->diff) {
        uint8_t *d = tool_calloc((size_t)r.fb_w * r.fb_h, 3);

        ref_diff_image(&ref, rgb, r.fb_w, r.fb_h, 8, NULL, d);
        rc = write_png(o->diff, d, r.fb_w, r.fb_h);
        free(d);
    }
    if (rc == 0) {
        print_summary(o, &s, tx, f.ntri - tx->ntri, &r, rgb != NULL ? &m : NULL, retained,
                      frame_bytes);
        if (rgb != NULL && o->max_err >= 0 && m.max_err[3] > o->max_err) {
            rc = tool_error(EXIT_MISMATCH, "max error %.2f levels exceeds --max-err %.2f",
                            m.max_err[3], o->max_err);
        }
    }
    free(rgb);
    free(r.fb);
    ref_image_free(&ref);
    stream_free(&kept);
    stream_free(&f);
    screen_free(&s);
    if (mesh.nvert > 0) {
        mesh_free(&mesh);
    }
    return rc;
}

static int
cmd_ref(const struct opts *o)
{
    struct screen s;
    struct stream f;
    struct ref_image ref;
    int rc;

    if (!o->scene || !o->out) {
        return tool_error(EXIT_USAGE, "ref: need SCENE and --out F.png (see --help)");
    }
    rc = refuse_options("ref", o, ~(GIVEN(OPT_PORT) | GIVEN(OPT_MODEL) | GIVEN(OPT_REF) |
                                    GIVEN(OPT_READBACK) | GIVEN(OPT_FB_CRC) |
                                    GIVEN(OPT_IMMEDIATE) | GIVEN(OPT_RETAINED) |
                                    GIVEN(OPT_FRAMES) | GIVEN(OPT_STEP) | GIVEN(OPT_OUT_DIR) |
                                    GIVEN(OPT_DIFF) | GIVEN(OPT_MAXERR) | GIVEN(OPT_FIRMWARE) |
                                    GIVEN(OPT_RUNNER) | GIVEN(OPT_TIMEOUT) | GIVEN(OPT_WINDOW)));
    if (rc == 0) {
        rc = check_outputs(o);
    }
    if (rc == 0) {
        rc = load_scene(o, &s, NULL);
    }
    if (rc) {
        return rc;
    }
    stream_build(&f, &s, &o->light, o->method, o->brdf);
    rc = render_ref(&f, &ref);
    if (rc == 0) {
        rc = write_png(o->out, ref.rgb, ref.width, ref.height);
        ref_image_free(&ref);
    }
    if (rc == 0 && o->json) {
        fputs("{\"scene\": ", stdout);
        text_json_string(stdout, o->scene);
        printf(", \"method\": \"%s\", \"brdf\": \"%s\", \"width\": %d, \"height\": %d, "
               "\"source_triangles\": %zu, \"culled\": %zu, \"clipped_away\": %zu, "
               "\"clip_split\": %zu, \"triangles\": %zu, \"out\": ",
               shade_method_name(o->method), shade_brdf_name(o->brdf), f.width, f.height,
               s.src_tris, s.culled, s.clipped_away, s.clip_split, f.ntri);
        text_json_string(stdout, o->out);
        fputs("}\n", stdout);
    } else if (rc == 0) {
        printf("reference %dx%d of %zu triangles written to %s\n", f.width, f.height, f.ntri,
               o->out);
    }
    stream_free(&f);
    screen_free(&s);
    return rc;
}

static int
cmd_spin(const struct opts *o)
{
    struct spin_opts so;
    int rc;

    if (!o->scene) {
        return tool_error(EXIT_USAGE, "spin: no MESH given (see tristream spin --help)");
    }
    if (!o->model == !o->port) {
        return tool_error(EXIT_USAGE, "spin: give exactly one of --port PORT and --model");
    }
    if (trifile_match(o->scene)) {
        return tool_error(EXIT_USAGE, "spin: %s is a .tri file (screen space); spin needs a mesh",
                          o->scene);
    }
    rc = refuse_options("spin", o, ~(GIVEN(OPT_OUT) | GIVEN(OPT_REF) | GIVEN(OPT_DIFF) |
                                     GIVEN(OPT_MAXERR) | GIVEN(OPT_SEND_ALL) |
                                     GIVEN(OPT_IMMEDIATE) | GIVEN(OPT_RETAINED) | GIVEN(OPT_NOCULL) |
                                     GIVEN(OPT_READBACK)));
    if (rc) {
        return rc;
    }
    memset(&so, 0, sizeof(so));
    so.scene = o->scene;
    so.port = o->port;
    so.out_dir = o->out_dir;
    so.po.firmware = o->firmware;
    so.po.runner = o->runner;
    so.po.verbose = o->verbose;
    so.so.verbose = o->verbose;
    so.so.progress = !o->json && progress_wanted();
    so.so.timeout_s = o->timeout_s;
    so.so.window = o->window;
    so.so.want_fb_crc = o->fb_crc;
    so.model = o->model;
    so.json = o->json;
    so.frames = o->frames;
    so.step = o->step;
    so.mo.keep_normals = o->keep_normals;
    so.mo.no_colors = o->color_given;
    so.view = o->view;
    if (!so.view.have_eye) {
        so.view.fit = VIEW_FIT_SPHERE; /* the same eye for every rotation (spin.c) */
    }
    so.light = o->light;
    so.method = o->method;
    so.brdf = o->brdf;
    return spin_run(&so);
}

static int
cmd_info(const struct opts *o)
{
    struct port_opts po = {o->firmware, o->runner, o->verbose};
    struct session_opts so = {o->verbose, 0, o->timeout_s, o->window, 0, 0};
    struct session ss;
    struct port p;
    int rc;

    if (!o->port || o->scene) {
        return tool_error(EXIT_USAGE, "info: need --port PORT and no SCENE");
    }
    rc = refuse_options("info", o, GIVEN(OPT_PORT) | GIVEN(OPT_JSON) | GIVEN(OPT_FIRMWARE) |
                                       GIVEN(OPT_RUNNER) | GIVEN(OPT_TIMEOUT) |
                                       GIVEN(OPT_WINDOW));
    if (rc) {
        return rc;
    }
    rc = port_open(o->port, &po, &p);
    if (rc) {
        return rc;
    }
    rc = session_open(&ss, &p, &so);
    if (rc == 0) {
        rc = session_info(&ss, stdout, o->json);
        session_close(&ss);
    }
    port_close(&p);
    return rc;
}

/* The summary on stdout is an output like the PNGs: a failed write (a full disk, a closed
 * pipe) is exit code 4, not success. */
static int
stdout_checked(int rc)
{
    if (fflush(stdout) != 0 || ferror(stdout)) {
        int err = errno != 0 ? errno : EIO;

        tool_error(EXIT_OUTPUT, "cannot write the standard output: %s", strerror(err));
        return rc != 0 ? rc : EXIT_OUTPUT;
    }
    return rc;
}

int
main(int argc, char **argv)
{
    const char *cmd = argc > 1 ? argv[1] : NULL;
    struct opts o;
    const char *help;
    int rc;

    /* A device that closes the connection must give an error message, not SIGPIPE. */
    signal(SIGPIPE, SIG_IGN);
    if (!cmd || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 ||
        strcmp(cmd, "help") == 0) {
        fputs(usage_main, cmd ? stdout : stderr);
        return cmd ? EXIT_OK : EXIT_USAGE;
    }
    if (strcmp(cmd, "render") == 0 || strcmp(cmd, "ref") == 0) {
        help = usage_render;
    } else if (strcmp(cmd, "spin") == 0) {
        help = usage_spin;
    } else if (strcmp(cmd, "info") == 0) {
        help = usage_info;
    } else if (strcmp(cmd, "ports") == 0) {
        help = usage_ports;
    } else {
        fputs(usage_main, stderr);
        return tool_error(EXIT_USAGE, "unknown command '%s'", cmd);
    }
    rc = parse_args(argc - 1, argv + 1, &o);
    if (rc < 0) {
        fputs(help, stdout);
        return EXIT_OK;
    }
    if (rc) {
        return rc;
    }
    if (strcmp(cmd, "render") == 0) {
        rc = cmd_render(&o);
    } else if (strcmp(cmd, "ref") == 0) {
        rc = cmd_ref(&o);
    } else if (strcmp(cmd, "spin") == 0) {
        rc = cmd_spin(&o);
    } else if (strcmp(cmd, "info") == 0) {
        rc = cmd_info(&o);
    } else {
        rc = refuse_options("ports", &o, GIVEN(OPT_JSON));
        if (rc == 0) {
            rc = ports_list(o.json);
        }
    }
    return stdout_checked(rc);
}
