/* V4L2 capture's streaming path against a simulated camera (device operations
 * substituted): format negotiation and refusal, mmap buffers, frame averaging through
 * dequeue/requeue, timeouts, release of every resource. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <linux/videodev2.h>
#include <string.h>
#include <sys/mman.h>
#include "zcfw/v4l2_capture.h"

#define FAKE_FD 77
#define MAX_BYTES 8192

/* The simulated camera. */
static struct fake {
    int open_errno;            /* open fails with this when non-zero */
    uint32_t caps;             /* device_caps reported */
    uint32_t offer_fmt;        /* 0: accept the requested format, else substitute this */
    uint32_t offer_w, offer_h; /* 0: accept the requested size */
    int sfmt_errno;            /* S_FMT fails with this when non-zero */
    uint32_t pad;              /* bytes of padding per line */
    int stall;                 /* poll never signals a frame */
    /* state */
    uint32_t fmt, w, h, bpl, size;
    int queued[4], streaming, streamoff, closed, mapped, unmapped;
    unsigned frame, next;
    uint8_t mem[4][MAX_BYTES];
} fk;

static void fake_reset(void)
{
    memset(&fk, 0, sizeof fk);
    fk.caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
}

static int fake_open(const char *path)
{
    (void)path;
    if (fk.open_errno) {
        errno = fk.open_errno;
        return -1;
    }
    return FAKE_FD;
}

/* Grey level of pixel (x, y) in frame k: a ramp that changes from frame to frame. */
static uint8_t pattern(unsigned x, unsigned y, unsigned k)
{
    return (uint8_t)((x * 7u + y * 13u + k * 3u + (k % 5u) * x) % 256u);
}

static void fill(uint8_t *m, unsigned k)
{
    unsigned step = fk.fmt == V4L2_PIX_FMT_YUYV ? 2u : 1u;
    memset(m, 0xEE, fk.size); /* padding and chroma: must not reach the average */
    for (unsigned y = 0; y < fk.h; y++)
        for (unsigned x = 0; x < fk.w; x++)
            m[y * fk.bpl + x * step] = pattern(x, y, k);
}

static int fake_ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    void *arg;
    va_start(ap, req);
    arg = va_arg(ap, void *);
    va_end(ap);
    assert_int_equal(fd, FAKE_FD);
    if (req == VIDIOC_QUERYCAP) {
        struct v4l2_capability *c = arg;
        strcpy((char *)c->card, "simulated camera");
        c->capabilities = fk.caps | V4L2_CAP_DEVICE_CAPS;
        c->device_caps = fk.caps;
        return 0;
    }
    if (req == VIDIOC_S_FMT) {
        struct v4l2_format *f = arg;
        if (fk.sfmt_errno) {
            errno = fk.sfmt_errno;
            return -1;
        }
        if (fk.offer_fmt)
            f->fmt.pix.pixelformat = fk.offer_fmt;
        if (fk.offer_w) {
            f->fmt.pix.width = fk.offer_w;
            f->fmt.pix.height = fk.offer_h;
        }
        fk.fmt = f->fmt.pix.pixelformat;
        fk.w = f->fmt.pix.width;
        fk.h = f->fmt.pix.height;
        fk.bpl = fk.w * (fk.fmt == V4L2_PIX_FMT_YUYV ? 2u : 1u) + fk.pad;
        fk.size = fk.bpl * fk.h;
        f->fmt.pix.bytesperline = fk.bpl;
        f->fmt.pix.sizeimage = fk.size;
        assert_true(fk.size <= MAX_BYTES || fk.offer_w);
        return 0;
    }
    if (req == VIDIOC_REQBUFS) {
        struct v4l2_requestbuffers *r = arg;
        assert_int_equal(r->memory, V4L2_MEMORY_MMAP);
        r->count = 4;
        return 0;
    }
    if (req == VIDIOC_QUERYBUF) {
        struct v4l2_buffer *b = arg;
        b->length = fk.size;
        b->m.offset = b->index * 4096u * 4u;
        return 0;
    }
    if (req == VIDIOC_QBUF) {
        struct v4l2_buffer *b = arg;
        assert_true(b->index < 4 && !fk.queued[b->index]);
        fk.queued[b->index] = 1;
        return 0;
    }
    if (req == VIDIOC_STREAMON) {
        fk.streaming = 1;
        return 0;
    }
    if (req == VIDIOC_STREAMOFF) {
        fk.streaming = 0;
        fk.streamoff++;
        return 0;
    }
    if (req == VIDIOC_DQBUF) {
        struct v4l2_buffer *b = arg;
        unsigned i = fk.next;
        if (!fk.streaming || !fk.queued[i]) {
            errno = EAGAIN; /* the capture code must have requeued every buffer */
            return -1;
        }
        fill(fk.mem[i], fk.frame);
        fk.queued[i] = 0;
        b->index = i;
        b->bytesused = fk.size;
        b->timestamp.tv_sec = fk.frame / 30u;
        b->timestamp.tv_usec = (fk.frame % 30u) * 33333u;
        fk.frame++;
        fk.next = (i + 1u) % 4u;
        return 0;
    }
    errno = ENOTTY;
    return -1;
}

static void *fake_mmap(size_t len, int fd, int64_t offset)
{
    assert_int_equal(fd, FAKE_FD);
    assert_true(len <= MAX_BYTES);
    fk.mapped++;
    return fk.mem[offset / (4096 * 4)];
}

static int fake_munmap(void *start, size_t len)
{
    (void)start;
    (void)len;
    fk.unmapped++;
    return 0;
}

static int fake_close(int fd)
{
    assert_int_equal(fd, FAKE_FD);
    fk.closed++;
    return 0;
}

static int fake_poll(int fd, int timeout_ms)
{
    (void)fd;
    (void)timeout_ms;
    return fk.stall ? 0 : 1;
}

static const zcfw_v4l2_ops fake_ops = {fake_open, fake_ioctl, fake_mmap, fake_munmap,
                                       fake_close, fake_poll};

static void check_average(zcfw_pixfmt fmt, uint32_t pad)
{
    enum { W = 20, H = 6, N = 32 };
    zcfw_v4l2 v;
    zcfw_avg avg;
    uint32_t sum[W * H];
    uint16_t out[W * H];
    uint64_t t0 = 99;
    fake_reset();
    fk.pad = pad;
    assert_int_equal(zcfw_v4l2_open_ops(&v, &fake_ops, "/dev/video9", fmt, W, H), ZCFW_OK);
    assert_int_equal(v.stride, (fmt == ZCFW_PIX_YUYV ? 2 * W : W) + pad);
    assert_int_equal(fk.mapped, 4);
    assert_int_equal(zcfw_avg_init(&avg, sum, W * H, W, H), ZCFW_OK);
    /* 32 frames through 4 buffers: each must be requeued after use */
    assert_int_equal(zcfw_v4l2_average(&v, &avg, N, 100, &t0), ZCFW_OK);
    assert_int_equal(t0, 0); /* driver timestamp of frame 0 */
    assert_int_equal(fk.frame, N);
    assert_int_equal(zcfw_avg_finish(&avg, out, W * H), ZCFW_OK);
    for (unsigned y = 0; y < H; y++)
        for (unsigned x = 0; x < W; x++) {
            unsigned total = 0;
            for (unsigned k = 0; k < N; k++)
                total += pattern(x, y, k);
            assert_int_equal(out[y * W + x], (total * 256u + N / 2) / N);
        }
    zcfw_v4l2_close(&v);
    assert_int_equal(fk.streamoff, 1);
    assert_int_equal(fk.unmapped, 4);
    assert_int_equal(fk.closed, 1);
    zcfw_v4l2_close(&v); /* twice is harmless */
    assert_int_equal(fk.closed, 1);
}

static void grey_frames_average_through_the_streaming_path(void **s)
{
    (void)s;
    check_average(ZCFW_PIX_GREY, 12);
}

static void yuyv_frames_average_their_luma(void **s)
{
    (void)s;
    check_average(ZCFW_PIX_YUYV, 0);
}

static void expect_open_error(zcfw_pixfmt fmt, int code, const char *needle)
{
    zcfw_v4l2 v;
    assert_int_equal(zcfw_v4l2_open_ops(&v, &fake_ops, "/dev/video9", fmt, 20, 6), code);
    if (strstr(v.err, needle) == NULL)
        print_error("message: %s\n", v.err);
    assert_non_null(strstr(v.err, needle));
    assert_non_null(strstr(v.err, "/dev/video9"));
    assert_int_equal(v.fd, -1);
    assert_int_equal(fk.unmapped, fk.mapped);
    assert_int_equal(fk.closed, fk.open_errno ? 0 : 1);
}

static void refused_or_substituted_formats_are_errors(void **s)
{
    (void)s;
    fake_reset();
    fk.offer_fmt = V4L2_PIX_FMT_MJPEG;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_FORMAT, "asked for GREY 20x6, the device offers MJPG 20x6");
    fake_reset();
    fk.offer_w = 640;
    fk.offer_h = 480;
    expect_open_error(ZCFW_PIX_YUYV, ZCFW_ERR_FORMAT, "asked for YUYV 20x6, the device offers YUYV 640x480");
    fake_reset();
    fk.sfmt_errno = EINVAL;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_FORMAT, "format GREY 20x6 refused");
    fake_reset();
    fk.sfmt_errno = EBUSY;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_BUSY, "refused (Device or resource busy)");
}

static void wrong_or_missing_devices_are_errors(void **s)
{
    (void)s;
    fake_reset();
    fk.caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_NODEV, "not a streaming video capture device");
    fake_reset();
    fk.caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE; /* no streaming I/O */
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_NODEV, "not a streaming video capture device");
    fake_reset();
    fk.open_errno = ENOENT;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_NODEV, "cannot open video device");
    fake_reset();
    fk.open_errno = EACCES;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_PERM, "Permission denied");
    fake_reset();
    fk.open_errno = ENOTTY;
    expect_open_error(ZCFW_PIX_GREY, ZCFW_ERR_NODEV, "not a V4L2 device");
    zcfw_v4l2 v;
    assert_int_equal(zcfw_v4l2_open_ops(&v, &fake_ops, "/dev/video9", ZCFW_PIX_GREY, 0, 6),
                     ZCFW_ERR_INVAL);
}

static void stalled_camera_times_out(void **s)
{
    (void)s;
    zcfw_v4l2 v;
    zcfw_avg avg;
    uint32_t sum[20 * 6];
    fake_reset();
    assert_int_equal(zcfw_v4l2_open_ops(&v, &fake_ops, "/dev/video9", ZCFW_PIX_GREY, 20, 6), ZCFW_OK);
    zcfw_avg_init(&avg, sum, 20 * 6, 20, 6);
    fk.stall = 1;
    assert_int_equal(zcfw_v4l2_average(&v, &avg, 4, 50, NULL), ZCFW_ERR_TIMEOUT);
    assert_non_null(strstr(v.err, "no frame within 50 ms"));
    assert_int_equal(avg.frames, 0);
    /* an accumulator of another size is refused */
    zcfw_avg_init(&avg, sum, 20 * 6, 6, 20);
    fk.stall = 0;
    assert_int_equal(zcfw_v4l2_average(&v, &avg, 4, 50, NULL), ZCFW_ERR_INVAL);
    zcfw_v4l2_close(&v);
    assert_int_equal(fk.unmapped, 4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grey_frames_average_through_the_streaming_path),
        cmocka_unit_test(yuyv_frames_average_their_luma),
        cmocka_unit_test(refused_or_substituted_formats_are_errors),
        cmocka_unit_test(wrong_or_missing_devices_are_errors),
        cmocka_unit_test(stalled_camera_times_out),
    };
    return cmocka_run_group_tests_name("firmware_tools/capture", tests, NULL, NULL);
}
