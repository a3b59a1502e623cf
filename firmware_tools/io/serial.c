/* termios serial port with timeouts and hang-up detection; see zcfw/serial.h. */
#include "zcfw/serial.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

static int fail(zcfw_serial *s, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->err, sizeof s->err, fmt, ap);
    va_end(ap);
    return code;
}

static int errno_code(int e)
{
    switch (e) {
    case ENOENT: case ENODEV: case ENXIO: return ZCFW_ERR_NODEV;
    case EACCES: case EPERM: return ZCFW_ERR_PERM;
    case EBUSY: return ZCFW_ERR_BUSY;
    case EIO: return ZCFW_ERR_HANGUP;
    default: return ZCFW_ERR_IO;
    }
}

int64_t zcfw_monotonic_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

int zcfw_serial_baud_ok(unsigned baud)
{
    return baud == 9600 || baud == 19200 || baud == 38400;
}

static speed_t baud_constant(unsigned baud)
{
    return baud == 9600 ? B9600 : baud == 19200 ? B19200 : B38400;
}

static int configure(zcfw_serial *s)
{
    struct termios t;
    if (tcgetattr(s->fd, &t) != 0)
        return fail(s, ZCFW_ERR_NODEV, "%s: not a serial port (%s)", s->path, strerror(errno));
    cfmakeraw(&t);
    t.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB | CSIZE | CRTSCTS);
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_iflag &= ~(tcflag_t)(IXON | IXOFF | IXANY);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (cfsetispeed(&t, baud_constant(s->baud)) != 0 ||
        cfsetospeed(&t, baud_constant(s->baud)) != 0 || tcsetattr(s->fd, TCSANOW, &t) != 0)
        return fail(s, ZCFW_ERR_IO, "%s: cannot set %u baud 8N1 (%s)", s->path, s->baud,
                    strerror(errno));
    return ZCFW_OK;
}

int zcfw_serial_open(zcfw_serial *s, const char *path, unsigned baud)
{
    if (s == NULL || path == NULL)
        return ZCFW_ERR_INVAL;
    s->fd = -1;
    s->err[0] = '\0';
    s->baud = baud;
    if (strlen(path) >= sizeof s->path)
        return fail(s, ZCFW_ERR_INVAL, "serial port path too long");
    strcpy(s->path, path);
    if (!zcfw_serial_baud_ok(baud))
        return fail(s, ZCFW_ERR_INVAL, "%s: baud rate %u not supported (9600, 19200, 38400)",
                    path, baud);
    return zcfw_serial_reopen(s);
}

int zcfw_serial_reopen(zcfw_serial *s)
{
    int rc;
    zcfw_serial_close(s);
    s->fd = open(s->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (s->fd < 0) {
        int e = errno;
        rc = errno_code(e);
        return fail(s, rc == ZCFW_ERR_HANGUP ? ZCFW_ERR_IO : rc, "%s: cannot open serial port (%s)",
                    s->path, strerror(e));
    }
    if ((rc = configure(s)) != ZCFW_OK) {
        zcfw_serial_close(s);
        return rc;
    }
    /* Exclusive: a second opener gets EBUSY, so two tools cannot interleave packets. */
    if (ioctl(s->fd, TIOCEXCL) != 0) {
        int e = errno;
        zcfw_serial_close(s);
        return fail(s, ZCFW_ERR_IO, "%s: cannot get exclusive access (%s)", s->path, strerror(e));
    }
    /* and an advisory lock, which also binds root (TIOCEXCL does not) */
    if (flock(s->fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        zcfw_serial_close(s);
        return fail(s, e == EWOULDBLOCK ? ZCFW_ERR_BUSY : ZCFW_ERR_IO,
                    "%s: serial port in use by another process (%s)", s->path, strerror(e));
    }
    s->err[0] = '\0';
    return ZCFW_OK;
}

void zcfw_serial_close(zcfw_serial *s)
{
    if (s != NULL && s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
}

int zcfw_serial_flush_input(zcfw_serial *s)
{
    if (s->fd < 0)
        return fail(s, ZCFW_ERR_HANGUP, "%s: port is closed", s->path);
    if (tcflush(s->fd, TCIFLUSH) != 0)
        return fail(s, ZCFW_ERR_IO, "%s: cannot flush input (%s)", s->path, strerror(errno));
    return ZCFW_OK;
}

/* poll for `events` until the deadline; ZCFW_OK when ready. Closes the port on hang-up. */
static int wait_ready(zcfw_serial *s, short events, int64_t deadline)
{
    for (;;) {
        struct pollfd p = {s->fd, events, 0};
        int64_t left = deadline - zcfw_monotonic_ms();
        int n = poll(&p, 1, left > 0 ? (int)left : 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return fail(s, ZCFW_ERR_IO, "%s: poll failed (%s)", s->path, strerror(errno));
        if (n == 0)
            return fail(s, ZCFW_ERR_TIMEOUT, "%s: no data within the timeout", s->path);
        if (p.revents & events)
            return ZCFW_OK;
        /* POLLHUP/POLLERR/POLLNVAL without readiness: the device went away */
        zcfw_serial_close(s);
        return fail(s, ZCFW_ERR_HANGUP, "%s: device hung up", s->path);
    }
}

int zcfw_serial_write(zcfw_serial *s, const uint8_t *buf, size_t n, int timeout_ms)
{
    int64_t deadline = zcfw_monotonic_ms() + timeout_ms;
    size_t done = 0;
    if (s->fd < 0)
        return fail(s, ZCFW_ERR_HANGUP, "%s: port is closed", s->path);
    while (done < n) {
        int rc = wait_ready(s, POLLOUT, deadline);
        ssize_t w;
        if (rc != ZCFW_OK)
            return rc;
        w = write(s->fd, buf + done, n - done);
        if (w < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        if (w < 0) {
            int e = errno;
            rc = errno_code(e);
            if (rc == ZCFW_ERR_HANGUP)
                zcfw_serial_close(s);
            return fail(s, rc == ZCFW_ERR_HANGUP ? rc : ZCFW_ERR_IO, "%s: write failed (%s)",
                        s->path, strerror(e));
        }
        done += (size_t)w;
    }
    return ZCFW_OK;
}

int zcfw_serial_read(zcfw_serial *s, uint8_t *buf, size_t cap, int timeout_ms, size_t *got)
{
    int64_t deadline = zcfw_monotonic_ms() + timeout_ms;
    *got = 0;
    if (s->fd < 0)
        return fail(s, ZCFW_ERR_HANGUP, "%s: port is closed", s->path);
    for (;;) {
        int rc = wait_ready(s, POLLIN, deadline);
        ssize_t r;
        if (rc != ZCFW_OK)
            return rc;
        r = read(s->fd, buf, cap);
        if (r > 0) {
            *got = (size_t)r;
            return ZCFW_OK;
        }
        if (r < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        if (r == 0 || errno == EIO || errno == ENXIO || errno == ENODEV) {
            /* end of file on a terminal, or EIO after the other side closed */
            zcfw_serial_close(s);
            return fail(s, ZCFW_ERR_HANGUP, "%s: device hung up", s->path);
        }
        return fail(s, ZCFW_ERR_IO, "%s: read failed (%s)", s->path, strerror(errno));
    }
}
