/*
 * Frame capture from a V4L2 device with mmap streaming, through libv4l2.
 *
 * zcfw_v4l2_open sets the pixel format (GREY or YUYV) and size, refusing to go on if
 * the driver substitutes another format or size; buffers are memory-mapped and queued.
 * zcfw_v4l2_average streams N consecutive frames into a zcfw_avg accumulator (the paper
 * averages 32 to suppress line jitter). Every failure leaves a message naming the
 * device in `err`.
 */
#ifndef ZCFW_V4L2_CAPTURE_H
#define ZCFW_V4L2_CAPTURE_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/average.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ZCFW_V4L2_BUFFERS 4

/*
 * Device operations. zcfw_v4l2_open uses the real ones (open(2) and libv4l2); a test
 * passes a simulated camera to zcfw_v4l2_open_ops to drive the same streaming code.
 * open returns a descriptor, or -1 with errno (ENOTTY: the file is not a V4L2 device).
 */
typedef struct zcfw_v4l2_ops {
    int (*open)(const char *path);
    int (*ioctl)(int fd, unsigned long request, ...);
    void *(*mmap)(size_t length, int fd, int64_t offset); /* MAP_FAILED on error */
    int (*munmap)(void *start, size_t length);
    int (*close)(int fd);
    int (*poll)(int fd, int timeout_ms); /* > 0 a frame is ready, 0 timeout, < 0 error */
} zcfw_v4l2_ops;

/* The real device operations. */
const zcfw_v4l2_ops *zcfw_v4l2_default_ops(void);

typedef struct zcfw_v4l2 {
    const zcfw_v4l2_ops *ops;
    int fd;                       /* -1 when closed */
    unsigned nbuf;
    void *start[ZCFW_V4L2_BUFFERS];
    size_t length[ZCFW_V4L2_BUFFERS];
    uint32_t width, height;       /* pixels, as the driver confirmed */
    uint32_t stride;              /* bytes per line */
    uint32_t sizeimage;           /* bytes per frame */
    zcfw_pixfmt fmt;
    int streaming;
    char path[256];
    char err[400];
} zcfw_v4l2;

/*
 * Open path, check it is a streaming capture device, set fmt at width x height, map
 * buffers. ZCFW_ERR_NODEV (no such device, or not a V4L2 capture device), ZCFW_ERR_PERM,
 * ZCFW_ERR_BUSY, ZCFW_ERR_FORMAT (format or size refused or changed by the driver),
 * ZCFW_ERR_IO. Everything is released on failure.
 */
int zcfw_v4l2_open(zcfw_v4l2 *v, const char *path, zcfw_pixfmt fmt, uint32_t width,
                   uint32_t height);

/* zcfw_v4l2_open through the given device operations. */
int zcfw_v4l2_open_ops(zcfw_v4l2 *v, const zcfw_v4l2_ops *ops, const char *path,
                       zcfw_pixfmt fmt, uint32_t width, uint32_t height);

/*
 * Stream `frames` consecutive frames into avg (initialized by the caller to the device
 * size), waiting at most timeout_ms per frame; *t_first_ns gets the driver timestamp of
 * the first frame (ns, may be NULL). ZCFW_ERR_TIMEOUT, ZCFW_ERR_IO, ZCFW_ERR_INVAL for a
 * mismatched accumulator.
 */
int zcfw_v4l2_average(zcfw_v4l2 *v, zcfw_avg *avg, unsigned frames, int timeout_ms,
                      uint64_t *t_first_ns);

/* Stop streaming, unmap, close; safe to call twice. */
void zcfw_v4l2_close(zcfw_v4l2 *v);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_V4L2_CAPTURE_H */
