/* V4L2 mmap streaming capture with libv4l2; see zcfw/v4l2_capture.h. */
#include "zcfw/v4l2_capture.h"
#include "zcfw/serial.h" /* zcfw_monotonic_ms */

#include <errno.h>
#include <fcntl.h>
#include <libv4l2.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

static int fail(zcfw_v4l2 *v, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->err, sizeof v->err, fmt, ap);
    va_end(ap);
    zcfw_v4l2_close(v);
    return code;
}

/* ioctl through the device operations, retried on EINTR. */
static int xioctl(zcfw_v4l2 *v, unsigned long req, void *arg)
{
    int r;
    do
        r = v->ops->ioctl(v->fd, req, arg);
    while (r < 0 && errno == EINTR);
    return r;
}

/* The real device: open(2), a raw VIDIOC_QUERYCAP so that a non-V4L2 file fails quietly
 * (libv4l2 would print its own messages), then libv4l2 with conversions off: GREY/YUYV
 * must be the device's own format, never an emulation. */
static int real_open(const char *path)
{
    struct v4l2_capability cap;
    int fd = open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC), e;
    if (fd < 0)
        return -1;
    if (ioctl(fd, VIDIOC_QUERYCAP, &cap) != 0 || v4l2_fd_open(fd, V4L2_DISABLE_CONVERSION) < 0) {
        e = errno == EINVAL ? ENOTTY : errno;
        close(fd);
        errno = e;
        return -1;
    }
    return fd;
}

static void *real_mmap(size_t len, int fd, int64_t offset)
{
    return v4l2_mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_SHARED, fd, (off_t)offset);
}

static int real_poll(int fd, int timeout_ms)
{
    struct pollfd p = {fd, POLLIN, 0};
    return poll(&p, 1, timeout_ms);
}

static const zcfw_v4l2_ops real_ops = {real_open, v4l2_ioctl, real_mmap, v4l2_munmap,
                                       v4l2_close, real_poll};

const zcfw_v4l2_ops *zcfw_v4l2_default_ops(void)
{
    return &real_ops;
}

static const char *fourcc_name(uint32_t f, char out[5])
{
    for (int i = 0; i < 4; i++) {
        char c = (char)((f >> (8 * i)) & 0xFF);
        out[i] = c >= 32 && c < 127 ? c : '?';
    }
    out[4] = '\0';
    return out;
}

static int set_format(zcfw_v4l2 *v, zcfw_pixfmt fmt, uint32_t width, uint32_t height)
{
    struct v4l2_format f;
    uint32_t want = fmt == ZCFW_PIX_GREY ? V4L2_PIX_FMT_GREY : V4L2_PIX_FMT_YUYV;
    uint32_t bpp = fmt == ZCFW_PIX_GREY ? 1u : 2u;
    char a[5], b[5];
    memset(&f, 0, sizeof f);
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    f.fmt.pix.width = width;
    f.fmt.pix.height = height;
    f.fmt.pix.pixelformat = want;
    f.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(v, VIDIOC_S_FMT, &f) != 0)
        return fail(v, errno == EBUSY ? ZCFW_ERR_BUSY : ZCFW_ERR_FORMAT,
                    "%s: format %s %ux%u refused (%s)", v->path, fourcc_name(want, a), width,
                    height, strerror(errno));
    /* The driver may substitute the nearest it supports: accept only what was asked. */
    if (f.fmt.pix.pixelformat != want || f.fmt.pix.width != width ||
        f.fmt.pix.height != height)
        return fail(v, ZCFW_ERR_FORMAT, "%s: asked for %s %ux%u, the device offers %s %ux%u",
                    v->path, fourcc_name(want, a), width, height,
                    fourcc_name(f.fmt.pix.pixelformat, b), f.fmt.pix.width, f.fmt.pix.height);
    v->fmt = fmt;
    v->width = width;
    v->height = height;
    v->stride = f.fmt.pix.bytesperline ? f.fmt.pix.bytesperline : width * bpp;
    v->sizeimage = f.fmt.pix.sizeimage ? f.fmt.pix.sizeimage : v->stride * height;
    if (v->stride < width * bpp || v->sizeimage < v->stride * (height - 1u) + width * bpp)
        return fail(v, ZCFW_ERR_FORMAT, "%s: driver reports %u bytes per line, %u per image "
                    "for %ux%u", v->path, v->stride, v->sizeimage, width, height);
    return ZCFW_OK;
}

static int map_buffers(zcfw_v4l2 *v)
{
    struct v4l2_requestbuffers req;
    memset(&req, 0, sizeof req);
    req.count = ZCFW_V4L2_BUFFERS;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(v, VIDIOC_REQBUFS, &req) != 0 || req.count < 2)
        return fail(v, ZCFW_ERR_IO, "%s: cannot get mmap buffers (%s)", v->path,
                    req.count < 2 && errno == 0 ? "fewer than 2" : strerror(errno));
    v->nbuf = req.count < ZCFW_V4L2_BUFFERS ? req.count : ZCFW_V4L2_BUFFERS;
    for (unsigned i = 0; i < v->nbuf; i++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (xioctl(v, VIDIOC_QUERYBUF, &b) != 0)
            return fail(v, ZCFW_ERR_IO, "%s: QUERYBUF %u failed (%s)", v->path, i, strerror(errno));
        v->start[i] = v->ops->mmap(b.length, v->fd, b.m.offset);
        if (v->start[i] == MAP_FAILED) {
            v->start[i] = NULL;
            return fail(v, ZCFW_ERR_IO, "%s: mmap of buffer %u failed (%s)", v->path, i,
                        strerror(errno));
        }
        v->length[i] = b.length;
        if (xioctl(v, VIDIOC_QBUF, &b) != 0)
            return fail(v, ZCFW_ERR_IO, "%s: QBUF %u failed (%s)", v->path, i, strerror(errno));
    }
    return ZCFW_OK;
}

int zcfw_v4l2_open(zcfw_v4l2 *v, const char *path, zcfw_pixfmt fmt, uint32_t width,
                   uint32_t height)
{
    return zcfw_v4l2_open_ops(v, zcfw_v4l2_default_ops(), path, fmt, width, height);
}

int zcfw_v4l2_open_ops(zcfw_v4l2 *v, const zcfw_v4l2_ops *ops, const char *path,
                       zcfw_pixfmt fmt, uint32_t width, uint32_t height)
{
    struct v4l2_capability cap;
    uint32_t caps;
    int rc;
    memset(v, 0, sizeof *v);
    v->fd = -1;
    v->ops = ops;
    snprintf(v->path, sizeof v->path, "%s", path);
    if ((fmt != ZCFW_PIX_GREY && fmt != ZCFW_PIX_YUYV) || width == 0 || height == 0 ||
        width > 16384 || height > 16384)
        return fail(v, ZCFW_ERR_INVAL, "%s: bad capture format or size %ux%u", v->path, width,
                    height);
    v->fd = ops->open(path);
    if (v->fd < 0) {
        int e = errno;
        v->fd = -1;
        if (e == ENOTTY)
            return fail(v, ZCFW_ERR_NODEV, "%s: not a V4L2 device (%s)", v->path, strerror(e));
        return fail(v, e == ENOENT || e == ENODEV || e == ENXIO ? ZCFW_ERR_NODEV
                       : e == EACCES || e == EPERM               ? ZCFW_ERR_PERM
                       : e == EBUSY                              ? ZCFW_ERR_BUSY
                                                                 : ZCFW_ERR_IO,
                    "%s: cannot open video device (%s)", v->path, strerror(e));
    }
    memset(&cap, 0, sizeof cap);
    if (xioctl(v, VIDIOC_QUERYCAP, &cap) != 0)
        return fail(v, ZCFW_ERR_NODEV, "%s: not a V4L2 device (%s)", v->path, strerror(errno));
    caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
        return fail(v, ZCFW_ERR_NODEV, "%s (%.32s): not a streaming video capture device",
                    v->path, (const char *)cap.card);
    if ((rc = set_format(v, fmt, width, height)) != ZCFW_OK)
        return rc;
    return map_buffers(v);
}

/* Wait up to timeout_ms for a filled buffer and dequeue it. */
static int dequeue(zcfw_v4l2 *v, struct v4l2_buffer *b, int timeout_ms)
{
    int64_t deadline = zcfw_monotonic_ms() + timeout_ms;
    for (;;) {
        int64_t left = deadline - zcfw_monotonic_ms();
        int n = left > 0 ? v->ops->poll(v->fd, (int)left) : 0;
        if (n < 0 && errno == EINTR)
            continue;
        if (n == 0) {
            snprintf(v->err, sizeof v->err, "%s: no frame within %d ms", v->path, timeout_ms);
            return ZCFW_ERR_TIMEOUT;
        }
        memset(b, 0, sizeof *b);
        b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b->memory = V4L2_MEMORY_MMAP;
        if (n > 0 && xioctl(v, VIDIOC_DQBUF, b) == 0)
            return ZCFW_OK;
        if (n > 0 && errno == EAGAIN)
            continue;
        snprintf(v->err, sizeof v->err, "%s: dequeuing a frame failed (%s)", v->path,
                 strerror(errno));
        return ZCFW_ERR_IO;
    }
}

int zcfw_v4l2_average(zcfw_v4l2 *v, zcfw_avg *avg, unsigned frames, int timeout_ms,
                      uint64_t *t_first_ns)
{
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (v->fd < 0 || avg == NULL || avg->width != v->width || avg->height != v->height ||
        frames == 0) {
        snprintf(v->err, sizeof v->err, "%s: accumulator does not match %ux%u", v->path,
                 v->width, v->height);
        return ZCFW_ERR_INVAL;
    }
    if (!v->streaming) {
        if (xioctl(v, VIDIOC_STREAMON, &type) != 0) {
            snprintf(v->err, sizeof v->err, "%s: STREAMON failed (%s)", v->path, strerror(errno));
            return ZCFW_ERR_IO;
        }
        v->streaming = 1;
    }
    for (unsigned k = 0; k < frames; k++) {
        struct v4l2_buffer b;
        int rc;
        if ((rc = dequeue(v, &b, timeout_ms)) != ZCFW_OK)
            return rc;
        if (k == 0 && t_first_ns != NULL)
            *t_first_ns = (uint64_t)b.timestamp.tv_sec * 1000000000u +
                          (uint64_t)b.timestamp.tv_usec * 1000u;
        rc = b.index < v->nbuf
                 ? zcfw_avg_add(avg, v->fmt, v->start[b.index],
                                b.bytesused && b.bytesused <= v->length[b.index]
                                    ? b.bytesused
                                    : v->length[b.index],
                                v->stride)
                 : ZCFW_ERR_IO;
        if (b.index < v->nbuf && xioctl(v, VIDIOC_QBUF, &b) != 0)
            rc = ZCFW_ERR_IO;
        if (rc != ZCFW_OK) {
            snprintf(v->err, sizeof v->err, "%s: frame %u unusable (%s)", v->path, k,
                     zcfw_status_str(rc));
            return rc;
        }
    }
    return ZCFW_OK;
}

void zcfw_v4l2_close(zcfw_v4l2 *v)
{
    if (v->fd >= 0 && v->streaming) {
        enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(v, VIDIOC_STREAMOFF, &type);
    }
    v->streaming = 0;
    for (unsigned i = 0; i < ZCFW_V4L2_BUFFERS; i++)
        if (v->start[i] != NULL) {
            v->ops->munmap(v->start[i], v->length[i]);
            v->start[i] = NULL;
        }
    if (v->fd >= 0) {
        v->ops->close(v->fd);
        v->fd = -1;
    }
}
