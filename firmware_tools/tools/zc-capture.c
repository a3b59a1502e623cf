/*
 * zc-capture: average N consecutive frames from a V4L2 camera into a 16-bit image and
 * record the motor positions in DIR/captures.csv, the manifest zoomcal reads.
 *
 *   zc-capture --device /dev/video0 --frames 32 --out DIR
 *              [--format grey|yuyv] [--image-size 640x480] [--count 1] [--frame-timeout 2000]
 *              [--lens visca:SOURCE [--address 1] [--timeout 200] | --chip CHIP --zoom A,B ...]
 *              [--axes FILE] [--units counts|steps|norm] [--max-move 2]
 *
 * SOURCE as in zc-lens: a tty path, udp:HOST[:PORT] or tcp:HOST:PORT. Old spellings still
 * accepted with a note: --size (--image-size), --timeout-ms (--frame-timeout), --encoders
 * (--chip).
 *
 * Per capture: positions are read, N frames streamed and averaged (the paper averages 32
 * to suppress line jitter), positions read again; if any axis moved by more than
 * --max-move raw units meanwhile the capture is refused (its frames mix two settings).
 * The image goes to DIR/capture_NNNN.pgm (16-bit PGM, value = mean grey * 256, first
 * free number) and a row to DIR/captures.csv; a JSON line per capture goes to stdout.
 * Without a position source the position columns stay empty. Exit 1 for a missing
 * device, a refused format, or a file that cannot be written.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "zcfw/cli.h"
#include "zcfw/files.h"
#include "zcfw/v4l2_capture.h"

static const char usage_head[] =
    "usage: zc-capture --device /dev/videoN --out DIR [--frames 32] [--format grey|yuyv]\n"
    "                  [--image-size WxH] [--count N] [--frame-timeout MS] [--max-move RAW]\n"
    "                  [--lens visca:SOURCE [--address A] [--baud B] [--timeout MS] | --chip CHIP\n"
    "                   --zoom A,B [--focus A,B] [--iris A,B]] [--axes FILE] [--units U]\n"
    "\n"
    "Average N frames of a V4L2 camera into a 16-bit PGM (value = mean grey x 256) and append\n"
    "the motor positions, read before and after, to DIR/captures.csv.\n"
    "\n"
    "  --device PATH        V4L2 device (default /dev/video0)\n"
    "  --out DIR            output directory, created if missing; required\n"
    "  --frames N           frames averaged per capture, 1..%u (default 32)\n"
    "  --format F           grey or yuyv (luma used) (default grey)\n"
    "  --image-size WxH     frame size in pixels, refused if the camera substitutes another\n"
    "                       (default 640x480; --size is the old spelling)\n"
    "  --count N            captures to take, 1..9999 (default 1)\n"
    "  --frame-timeout MS   wait for each frame, milliseconds (default 2000; --timeout-ms is\n"
    "                       the old spelling)\n"
    "  --max-move RAW       refuse a capture when an axis moved more than this many raw units\n"
    "                       during its frames (default 2)\n"
    "  --lens visca:SOURCE  the lens (SOURCE as --port below), or encoders: --chip CHIP\n"
    "                       --zoom A,B [--focus A,B] [--iris A,B] (line offsets 0..1023)\n";
static const char usage_tail[] =
    "  --axes FILE          axis config (axis,lo,hi,counts_per_step) for --units steps|norm\n"
    "  --units U            counts (default), steps or norm\n"
    "  --help, --version\n"
    "Exit status: 0 ok, 1 a missing device, a refused format or an unwritable file, 2 usage.\n";
static char usage[6144];

typedef struct opts {
    zcfw_source_opts src;
    const char *device, *out;
    unsigned frames, count, width, height, timeout_ms, max_move;
    zcfw_pixfmt fmt;
} opts;

static int parse_size(const char *v, unsigned *w, unsigned *h)
{
    char *end;
    unsigned long a, b;
    if (v == NULL || *v < '1' || *v > '9')
        return 0;
    a = strtoul(v, &end, 10);
    if (*end != 'x' || end[1] < '1' || end[1] > '9')
        return 0;
    b = strtoul(end + 1, &end, 10);
    if (*end != '\0' || a > 16384 || b > 16384)
        return 0;
    *w = (unsigned)a;
    *h = (unsigned)b;
    return 1;
}

static int option(void *ctx, const char *name, const char *value, char *err, size_t cap)
{
    opts *o = ctx;
    if (strcmp(name, "--device") == 0)
        o->device = value;
    else if (strcmp(name, "--out") == 0)
        o->out = value;
    else if (strcmp(name, "--frames") == 0) {
        if (!zcfw_cli_unsigned(value, 1, ZCFW_AVG_MAX_FRAMES, &o->frames))
            return snprintf(err, cap, "--frames %s: expected 1..%u", value, ZCFW_AVG_MAX_FRAMES), -1;
    } else if (strcmp(name, "--count") == 0) {
        if (!zcfw_cli_unsigned(value, 1, 9999, &o->count))
            return snprintf(err, cap, "--count %s: expected 1..9999 captures", value), -1;
    } else if (strcmp(name, "--frame-timeout") == 0 || strcmp(name, "--timeout-ms") == 0) {
        if (strcmp(name, "--timeout-ms") == 0)
            zcfw_cli_deprecated("--timeout-ms", "--frame-timeout (--timeout is the lens's)");
        if (!zcfw_cli_unsigned(value, 1, 600000, &o->timeout_ms))
            return snprintf(err, cap, "%s %s: expected milliseconds 1..600000 per frame", name,
                            value), -1;
    } else if (strcmp(name, "--max-move") == 0) {
        if (!zcfw_cli_unsigned(value, 0, 1000000, &o->max_move))
            return snprintf(err, cap, "--max-move %s: expected raw units >= 0", value), -1;
    } else if (strcmp(name, "--image-size") == 0 || strcmp(name, "--size") == 0) {
        if (strcmp(name, "--size") == 0)
            zcfw_cli_deprecated("--size", "--image-size");
        if (!parse_size(value, &o->width, &o->height))
            return snprintf(err, cap, "%s %s: expected WIDTHxHEIGHT, e.g. 640x480", name, value), -1;
    } else if (strcmp(name, "--format") == 0) {
        if (strcmp(value, "grey") == 0 || strcmp(value, "GREY") == 0)
            o->fmt = ZCFW_PIX_GREY;
        else if (strcmp(value, "yuyv") == 0 || strcmp(value, "YUYV") == 0)
            o->fmt = ZCFW_PIX_YUYV;
        else
            return snprintf(err, cap, "--format %s: expected grey or yuyv", value), -1;
    } else {
        return zcfw_source_option(&o->src, name, value, err, cap);
    }
    return 1;
}

/* First capture_NNNN.pgm not yet in dir. */
static int next_name(const char *dir, char *name, size_t cap, char *path, size_t pcap)
{
    for (unsigned k = 1; k <= 9999; k++) {
        snprintf(name, cap, "capture_%04u.pgm", k);
        if (snprintf(path, pcap, "%s/%s", dir, name) >= (int)pcap)
            return 0;
        if (access(path, F_OK) != 0)
            return 1;
    }
    return 0;
}

typedef struct capture_ctx {
    const opts *o;
    zcfw_source *src; /* NULL without a position source */
    zcfw_v4l2 *cam;
    zcfw_avg avg;
    uint16_t *image;
} capture_ctx;

static int capture_one(capture_ctx *c)
{
    const opts *o = c->o;
    zcfw_positions before, after;
    zcfw_manifest_row row;
    char path[4096], err[4200];
    int rc;
    memset(&before, 0, sizeof before);
    if (c->src != NULL && (rc = zcfw_source_read(c->src, &before), zcfw_source_print_notices(c->src, "zc-capture"), rc) != ZCFW_OK) {
        zcfw_cli_error("zc-capture", c->src->err);
        return ZCFW_EXIT_ERROR;
    }
    zcfw_avg_init(&c->avg, c->avg.sum, (size_t)o->width * o->height, o->width, o->height);
    if ((rc = zcfw_v4l2_average(c->cam, &c->avg, o->frames, (int)o->timeout_ms, NULL)) != ZCFW_OK) {
        zcfw_cli_error("zc-capture", c->cam->err);
        return ZCFW_EXIT_ERROR;
    }
    if (c->src != NULL) {
        rc = zcfw_source_read(c->src, &after);
        zcfw_source_print_notices(c->src, "zc-capture");
        if (rc != ZCFW_OK) {
            zcfw_cli_error("zc-capture", c->src->err);
            return ZCFW_EXIT_ERROR;
        }
        for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
            int64_t d = after.raw[a] - before.raw[a];
            if (before.has[a] && (d > (int64_t)o->max_move || -d > (int64_t)o->max_move)) {
                fprintf(stderr, "zc-capture: %s moved from %lld to %lld during the %u frames: "
                        "capture refused (hold the motors still, or raise --max-move)\n",
                        zcfw_axis_name(a), (long long)before.raw[a], (long long)after.raw[a],
                        o->frames);
                return ZCFW_EXIT_ERROR;
            }
        }
    } else {
        before.t_us = zcfw_wall_us();
    }
    zcfw_avg_finish(&c->avg, c->image, (size_t)o->width * o->height);
    memset(&row, 0, sizeof row);
    if (!next_name(o->out, row.file, sizeof row.file, path, sizeof path)) {
        fprintf(stderr, "zc-capture: %s: no free capture_NNNN.pgm name\n", o->out);
        return ZCFW_EXIT_ERROR;
    }
    if (zcfw_write_pgm16(path, o->width, o->height, c->image, err, sizeof err) != ZCFW_OK) {
        zcfw_cli_error("zc-capture", err);
        return ZCFW_EXIT_ERROR;
    }
    for (int a = 0; a < ZCFW_AXIS_COUNT; a++) {
        row.has_pos[a] = before.has[a];
        row.pos[a] = before.value[a];
    }
    row.frames = o->frames;
    row.t_sec = before.t_us / 1000000;
    row.t_usec = (uint32_t)(before.t_us % 1000000);
    if (zcfw_manifest_append(o->out, &row, err, sizeof err) != ZCFW_OK) {
        zcfw_cli_error("zc-capture", err);
        remove(path);
        return ZCFW_EXIT_ERROR;
    }
    printf("{\"file\":\"%s\",\"frames\":%u,", row.file, o->frames);
    zcfw_cli_print_positions(stdout, &before);
    printf("}\n");
    fflush(stdout);
    return ZCFW_EXIT_OK;
}

int main(int argc, char **argv)
{
    opts o;
    zcfw_v4l2 cam;
    zcfw_source src;
    capture_ctx c;
    int rc, have_src;
    memset(&o, 0, sizeof o);
    {
        char head[sizeof usage_head + 16];
        snprintf(head, sizeof head, usage_head, ZCFW_AVG_MAX_FRAMES);
        snprintf(usage, sizeof usage, "%s%s%s", head, zcfw_cli_lens_help, usage_tail);
    }
    zcfw_source_opts_init(&o.src);
    o.device = "/dev/video0";
    o.frames = 32;
    o.count = 1;
    o.width = 640;
    o.height = 480;
    o.timeout_ms = 2000;
    o.max_move = 2;
    o.fmt = ZCFW_PIX_GREY;
    rc = zcfw_cli_parse(argc, argv, zcfw_source_is_flag, option, &o, usage);
    if (rc != 0)
        return rc == 3 ? ZCFW_EXIT_OK : rc;
    if (o.out == NULL)
        return zcfw_cli_missing("zc-capture", "--out DIR", usage);
    have_src = o.src.chip != NULL || o.src.port != NULL || o.src.axis[0].enabled ||
               o.src.axis[1].enabled || o.src.axis[2].enabled;
    if (zcfw_v4l2_open(&cam, o.device, o.fmt, o.width, o.height) != ZCFW_OK) {
        zcfw_cli_error("zc-capture", cam.err);
        return ZCFW_EXIT_ERROR;
    }
    if (have_src && (rc = zcfw_cli_open_source("zc-capture", &src, &o.src)) != ZCFW_EXIT_OK) {
        zcfw_v4l2_close(&cam);
        return rc;
    }
    if (mkdir(o.out, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "zc-capture: %s: cannot create directory (%s)\n", o.out, strerror(errno));
        rc = ZCFW_EXIT_ERROR;
        goto done;
    }
    memset(&c, 0, sizeof c);
    c.o = &o;
    c.src = have_src ? &src : NULL;
    c.cam = &cam;
    c.avg.sum = malloc(sizeof(uint32_t) * o.width * o.height);
    c.image = malloc(sizeof(uint16_t) * o.width * o.height);
    rc = ZCFW_EXIT_OK;
    if (c.avg.sum == NULL || c.image == NULL) {
        fprintf(stderr, "zc-capture: out of memory for %ux%u\n", o.width, o.height);
        rc = ZCFW_EXIT_ERROR;
    }
    zcfw_cli_catch_signals();
    for (unsigned k = 0; rc == ZCFW_EXIT_OK && k < o.count && !zcfw_cli_stop; k++)
        rc = capture_one(&c);
    free(c.avg.sum);
    free(c.image);
done:
    if (have_src) {
        zcfw_source_print_summary(&src, "zc-capture");
        zcfw_source_close(&src);
    }
    zcfw_v4l2_close(&cam);
    return rc;
}
