/* UDP and TCP lens sources; see zcfw/net.h. */
#include "zcfw/net.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>
#include "zcfw/serial.h"

static int fail(zcfw_net *n, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(n->err, sizeof n->err, fmt, ap);
    va_end(ap);
    return code;
}

int zcfw_net_is_spec(const char *spec)
{
    return spec != NULL && (strncmp(spec, "udp:", 4) == 0 || strncmp(spec, "tcp:", 4) == 0);
}

int zcfw_net_parse(const char *spec, int *kind, char *host, size_t hcap, unsigned *port,
                   char *err, size_t ecap)
{
    const char *h, *colon = NULL, *end;
    size_t hl;
    if (!zcfw_net_is_spec(spec)) {
        snprintf(err, ecap, "%s: expected udp:HOST[:PORT] or tcp:HOST:PORT", spec ? spec : "");
        return ZCFW_ERR_INVAL;
    }
    *kind = spec[0] == 'u' ? ZCFW_NET_UDP : ZCFW_NET_TCP;
    h = spec + 4;
    if (*h == '[') { /* [IPv6]:PORT */
        end = strchr(h, ']');
        if (end == NULL || end == h + 1) {
            snprintf(err, ecap, "%s: unterminated or empty [IPv6 address]", spec);
            return ZCFW_ERR_INVAL;
        }
        h++;
        hl = (size_t)(end - h);
        if (end[1] == ':')
            colon = end + 1;
        else if (end[1] != '\0') {
            snprintf(err, ecap, "%s: expected :PORT after the ]", spec);
            return ZCFW_ERR_INVAL;
        }
    } else {
        colon = strrchr(h, ':');
        hl = colon ? (size_t)(colon - h) : strlen(h);
        if (colon != NULL && memchr(h, ':', hl) != NULL) {
            snprintf(err, ecap, "%s: put an IPv6 address in brackets, e.g. udp:[::1]:52381", spec);
            return ZCFW_ERR_INVAL;
        }
    }
    if (hl == 0 || hl >= hcap) {
        snprintf(err, ecap, "%s: %s host name", spec, hl == 0 ? "missing" : "too long a");
        return ZCFW_ERR_INVAL;
    }
    memcpy(host, h, hl);
    host[hl] = '\0';
    if (colon == NULL) {
        if (*kind == ZCFW_NET_TCP) {
            snprintf(err, ecap, "%s: tcp: needs a port, tcp:HOST:PORT", spec);
            return ZCFW_ERR_INVAL;
        }
        *port = 52381;
        return ZCFW_OK;
    }
    {
        char *e;
        unsigned long v;
        if (colon[1] < '0' || colon[1] > '9' || (v = strtoul(colon + 1, &e, 10), *e != '\0') ||
            v < 1 || v > 65535) {
            snprintf(err, ecap, "%s: port \"%s\" is not a number 1..65535", spec, colon + 1);
            return ZCFW_ERR_INVAL;
        }
        *port = (unsigned)v;
    }
    return ZCFW_OK;
}

/* Non-blocking connect of fd to ai within timeout_ms. */
static int connect_within(int fd, const struct addrinfo *ai, int timeout_ms, int *err_out)
{
    struct pollfd p;
    int e = 0;
    socklen_t el = sizeof e;
    if (connect(fd, ai->ai_addr, ai->ai_addrlen) == 0)
        return ZCFW_OK;
    if (errno != EINPROGRESS) {
        *err_out = errno;
        return ZCFW_ERR_NODEV;
    }
    p.fd = fd;
    p.events = POLLOUT;
    p.revents = 0;
    if (poll(&p, 1, timeout_ms) <= 0) {
        *err_out = ETIMEDOUT;
        return ZCFW_ERR_TIMEOUT;
    }
    if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &el) != 0 || e != 0) {
        *err_out = e ? e : errno;
        return ZCFW_ERR_NODEV;
    }
    return ZCFW_OK;
}

static int do_open(zcfw_net *n, int timeout_ms)
{
    struct addrinfo hints, *res = NULL, *ai;
    char port[16];
    int rc = ZCFW_ERR_NODEV, gai, e = 0;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = n->kind == ZCFW_NET_UDP ? SOCK_DGRAM : SOCK_STREAM;
    snprintf(port, sizeof port, "%u", n->port);
    gai = getaddrinfo(n->host, port, &hints, &res);
    if (gai != 0)
        return fail(n, ZCFW_ERR_NODEV, "%s: cannot resolve host %s (%s)", n->name, n->host,
                    gai_strerror(gai));
    for (ai = res; ai != NULL; ai = ai->ai_next) {
        int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                        ai->ai_protocol);
        if (fd < 0) {
            e = errno;
            continue;
        }
        rc = connect_within(fd, ai, timeout_ms, &e);
        if (rc == ZCFW_OK) {
            if (n->kind == ZCFW_NET_TCP) {
                int one = 1;
                setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            }
            n->fd = fd;
            break;
        }
        close(fd);
    }
    freeaddrinfo(res);
    if (n->fd < 0)
        return fail(n, rc == ZCFW_ERR_TIMEOUT ? ZCFW_ERR_TIMEOUT : ZCFW_ERR_NODEV,
                    "%s: cannot connect (%s)", n->name, strerror(e ? e : ECONNREFUSED));
    return ZCFW_OK;
}

int zcfw_net_open(zcfw_net *n, const char *spec, int timeout_ms)
{
    int rc;
    if (n == NULL || spec == NULL)
        return ZCFW_ERR_INVAL;
    memset(n, 0, sizeof *n);
    n->fd = -1;
    rc = zcfw_net_parse(spec, &n->kind, n->host, sizeof n->host, &n->port, n->err,
                        sizeof n->err);
    if (rc != ZCFW_OK)
        return rc;
    if (strchr(n->host, ':') != NULL)
        snprintf(n->name, sizeof n->name, "%s:[%s]:%u", n->kind == ZCFW_NET_UDP ? "udp" : "tcp",
                 n->host, n->port);
    else
        snprintf(n->name, sizeof n->name, "%s:%s:%u", n->kind == ZCFW_NET_UDP ? "udp" : "tcp",
                 n->host, n->port);
    return do_open(n, timeout_ms);
}

int zcfw_net_reopen(zcfw_net *n, int timeout_ms)
{
    zcfw_net_close(n);
    n->err[0] = '\0';
    return do_open(n, timeout_ms);
}

void zcfw_net_close(zcfw_net *n)
{
    if (n != NULL && n->fd >= 0) {
        close(n->fd);
        n->fd = -1;
    }
}

/* The TCP peer went away: close and report. */
static int hung_up(zcfw_net *n, int e)
{
    zcfw_net_close(n);
    return fail(n, ZCFW_ERR_HANGUP, "%s: connection closed by the camera (%s)", n->name,
                e ? strerror(e) : "end of stream");
}

int zcfw_net_flush_input(zcfw_net *n)
{
    uint8_t buf[256];
    if (n->fd < 0)
        return fail(n, ZCFW_ERR_HANGUP, "%s: not connected", n->name);
    for (;;) {
        ssize_t r = recv(n->fd, buf, sizeof buf, MSG_DONTWAIT);
        if (r > 0)
            continue;
        if (r == 0 && n->kind == ZCFW_NET_TCP)
            return hung_up(n, 0);
        if (r < 0 && n->kind == ZCFW_NET_TCP && (errno == ECONNRESET || errno == EPIPE))
            return hung_up(n, errno);
        return ZCFW_OK; /* EAGAIN, or a UDP ICMP error: nothing more to discard */
    }
}

int zcfw_net_send(zcfw_net *n, const uint8_t *buf, size_t len, int timeout_ms)
{
    int64_t deadline = zcfw_monotonic_ms() + timeout_ms;
    size_t off = 0;
    if (n->fd < 0)
        return fail(n, ZCFW_ERR_HANGUP, "%s: not connected", n->name);
    while (off < len) {
        ssize_t w = send(n->fd, buf + off, len - off, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w >= 0) {
            off += (size_t)w;
            continue;
        }
        if (errno == EINTR)
            continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) {
            struct pollfd p = {n->fd, POLLOUT, 0};
            int64_t left = deadline - zcfw_monotonic_ms();
            if (left <= 0 || poll(&p, 1, (int)left) <= 0)
                return fail(n, ZCFW_ERR_TIMEOUT, "%s: cannot send within %d ms", n->name,
                            timeout_ms);
            continue;
        }
        if (n->kind == ZCFW_NET_UDP && errno == ECONNREFUSED)
            return ZCFW_OK; /* an earlier datagram's ICMP error: this one is not lost for it */
        if (n->kind == ZCFW_NET_TCP && (errno == EPIPE || errno == ECONNRESET))
            return hung_up(n, errno);
        return fail(n, ZCFW_ERR_IO, "%s: send failed (%s)", n->name, strerror(errno));
    }
    return ZCFW_OK;
}

int zcfw_net_recv(zcfw_net *n, uint8_t *buf, size_t cap, int timeout_ms, size_t *got)
{
    int64_t deadline = zcfw_monotonic_ms() + timeout_ms;
    *got = 0;
    if (n->fd < 0)
        return fail(n, ZCFW_ERR_HANGUP, "%s: not connected", n->name);
    for (;;) {
        struct pollfd p = {n->fd, POLLIN, 0};
        int64_t left = deadline - zcfw_monotonic_ms();
        int pr;
        ssize_t r;
        if (left < 0)
            left = 0;
        pr = poll(&p, 1, (int)left);
        if (pr < 0 && errno == EINTR)
            continue;
        if (pr < 0)
            return fail(n, ZCFW_ERR_IO, "%s: poll failed (%s)", n->name, strerror(errno));
        if (pr == 0)
            return ZCFW_ERR_TIMEOUT;
        r = recv(n->fd, buf, cap, MSG_DONTWAIT);
        if (r > 0) {
            *got = (size_t)r;
            return ZCFW_OK;
        }
        if (r == 0 && n->kind == ZCFW_NET_TCP)
            return hung_up(n, 0);
        if (r == 0)
            continue; /* an empty datagram: nothing in it */
        if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)
            continue;
        if (n->kind == ZCFW_NET_UDP && (errno == ECONNREFUSED || errno == EHOSTUNREACH ||
                                       errno == ENETUNREACH)) {
            /* ICMP error for an earlier datagram: keep waiting out the timeout */
            struct timespec ts = {0, 2000000L};
            if (zcfw_monotonic_ms() >= deadline)
                return ZCFW_ERR_TIMEOUT;
            nanosleep(&ts, NULL);
            continue;
        }
        if (n->kind == ZCFW_NET_TCP && (errno == ECONNRESET || errno == EPIPE))
            return hung_up(n, errno);
        return fail(n, ZCFW_ERR_IO, "%s: receive failed (%s)", n->name, strerror(errno));
    }
}
