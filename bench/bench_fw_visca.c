/*
 * VISCA inquiry round trip, side by side in one process: a simulated camera on a
 * pseudo-terminal (the serial path; a pty has no baud-rate delay, so this is the
 * software's cost, not the wire's: 7 + 5 bytes at 9600 baud 8N1 add 12.5 ms on a real
 * line), on loopback UDP (Sony VISCA over IP framing, sequence numbers) and on a loopback
 * raw VISCA TCP stream. Each camera is a thread answering CAM_ZoomPosInq at once; the
 * timed call is zcfw_visca_port_inquire (encode, send, receive, match, decode). Prints
 * median and p99 per transport and the ratios to the pty.
 */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include "zcfw/visca_port.h"

enum { N = 3000, WARM = 100 };

typedef struct cam {
    int fd;        /* pty master, UDP socket or TCP listener */
    int kind;      /* 0 pty, 1 udp, 2 tcp */
    volatile int stop;
    pthread_t thread;
} cam;

static const uint8_t zoom_reply[7] = {0x90, 0x50, 0x01, 0x02, 0x03, 0x04, 0xFF};

/* A stream camera: every inquiry (bytes up to 0xFF) answered with the zoom reply. */
static void serve_stream(cam *c, int fd)
{
    uint8_t buf[256];
    while (!c->stop) {
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, 20) <= 0)
            continue;
        ssize_t r = read(fd, buf, sizeof buf);
        if (r <= 0)
            return;
        for (ssize_t i = 0; i < r; i++)
            if (buf[i] == 0xFF && write(fd, zoom_reply, sizeof zoom_reply) < 0)
                return;
    }
}

static void *cam_main(void *arg)
{
    cam *c = arg;
    if (c->kind == 0) {
        serve_stream(c, c->fd);
    } else if (c->kind == 2) {
        while (!c->stop) {
            struct pollfd p = {c->fd, POLLIN, 0};
            if (poll(&p, 1, 20) <= 0)
                continue;
            int conn = accept(c->fd, NULL, NULL);
            if (conn >= 0) {
                serve_stream(c, conn);
                close(conn);
            }
        }
    } else {
        uint8_t d[64], out[64];
        while (!c->stop) {
            struct sockaddr_in peer;
            socklen_t pl = sizeof peer;
            struct pollfd p = {c->fd, POLLIN, 0};
            if (poll(&p, 1, 20) <= 0)
                continue;
            ssize_t r = recvfrom(c->fd, d, sizeof d, 0, (struct sockaddr *)&peer, &pl);
            if (r < 9)
                continue;
            memcpy(out + 4, d + 4, 4); /* the sequence number answered */
            if (d[0] == 0x02) {        /* RESET: acknowledge */
                out[0] = 0x02, out[1] = 0x01, out[2] = 0, out[3] = 1, out[8] = 0x01;
                sendto(c->fd, out, 9, 0, (struct sockaddr *)&peer, pl);
            } else {
                out[0] = 0x01, out[1] = 0x11, out[2] = 0, out[3] = 7;
                memcpy(out + 8, zoom_reply, 7);
                sendto(c->fd, out, 15, 0, (struct sockaddr *)&peer, pl);
            }
        }
    }
    return NULL;
}

static int net_cam(cam *c, int kind, char *spec, size_t cap)
{
    struct sockaddr_in a;
    socklen_t al = sizeof a;
    c->kind = kind;
    c->fd = socket(AF_INET, kind == 1 ? SOCK_DGRAM : SOCK_STREAM, 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (c->fd < 0 || bind(c->fd, (struct sockaddr *)&a, sizeof a) != 0 ||
        getsockname(c->fd, (struct sockaddr *)&a, &al) != 0 || (kind == 2 && listen(c->fd, 2) != 0))
        return -1;
    snprintf(spec, cap, "%s:127.0.0.1:%u", kind == 1 ? "udp" : "tcp", ntohs(a.sin_port));
    return 0;
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Time N zoom inquiries through the port; median and p99 in microseconds. */
static int measure(const char *source, double *median, double *p99, unsigned *timeouts)
{
    static double lat[N];
    zcfw_visca_port p;
    zcfw_visca_lens l;
    if (zcfw_visca_port_open(&p, source, 38400, 1) != ZCFW_OK) {
        fprintf(stderr, "bench_fw_visca: %s\n", p.err);
        return -1;
    }
    p.timeout_ms = 100;
    for (int k = 0; k < WARM + N; k++) {
        double t0 = now_us();
        int rc = zcfw_visca_port_inquire(&p, ZCFW_VISCA_INQ_ZOOM, &l);
        double dt = now_us() - t0;
        if (rc != ZCFW_OK || l.zoom != 0x1234) {
            fprintf(stderr, "bench_fw_visca: %s: inquiry failed: %s\n", source, p.err);
            zcfw_visca_port_close(&p);
            return -1;
        }
        if (k >= WARM)
            lat[k - WARM] = dt;
    }
    *timeouts = p.timeouts + p.retransmits;
    zcfw_visca_port_close(&p);
    qsort(lat, N, sizeof lat[0], cmp_double);
    *median = lat[N / 2];
    *p99 = lat[(N * 99) / 100];
    return 0;
}

int main(void)
{
    cam c[3];
    char spec[3][64], name[64];
    int slave;
    struct termios t;
    double med[3], p99[3];
    unsigned to[3];
    static const char *const label[3] = {"serial (pty)", "VISCA over IP (UDP)", "raw VISCA (TCP)"};
    memset(c, 0, sizeof c);
    if (openpty(&c[0].fd, &slave, name, NULL, NULL) != 0) {
        fprintf(stderr, "bench_fw_visca: no pty\n");
        return 1;
    }
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    snprintf(spec[0], sizeof spec[0], "%s", name);
    if (net_cam(&c[1], 1, spec[1], sizeof spec[1]) != 0 || net_cam(&c[2], 2, spec[2], sizeof spec[2]) != 0) {
        fprintf(stderr, "bench_fw_visca: no loopback sockets\n");
        return 1;
    }
    for (int i = 0; i < 3; i++)
        pthread_create(&c[i].thread, NULL, cam_main, &c[i]);
    printf("VISCA inquiry round trip (CAM_ZoomPosInq, %d inquiries each after %d warm-up)\n", N, WARM);
    int rc = 0;
    for (int i = 0; i < 3 && rc == 0; i++) {
        rc = measure(spec[i], &med[i], &p99[i], &to[i]);
        if (rc == 0)
            printf("  %-22s median %8.1f us   p99 %8.1f us   timeouts+retransmissions %u\n",
                   label[i], med[i], p99[i], to[i]);
    }
    if (rc == 0)
        printf("  ratio to the pty: UDP median %.2f, p99 %.2f; TCP median %.2f, p99 %.2f\n",
               med[1] / med[0], p99[1] / p99[0], med[2] / med[0], p99[2] / p99[0]);
    for (int i = 0; i < 3; i++) {
        c[i].stop = 1;
        pthread_join(c[i].thread, NULL);
        close(c[i].fd);
    }
    close(slave);
    return rc == 0 ? 0 : 1;
}
