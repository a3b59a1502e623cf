/*
 * Simulated network VISCA cameras on 127.0.0.1 (ephemeral ports), for the UDP/TCP tests,
 * the tool tests and the round-trip benchmark. Header-only; include after cmocka.h (or
 * define NETSIM_ASSERT first) and after visca_sim.h (its sim_answer builds the replies).
 *
 * UDP: Sony VISCA over IP as the camera sees it, parsed here by hand (not by the code
 * under test): RESET (0x0200, 01) is acknowledged (0x0201, 01) with its number and clears
 * the duplicate memory; an inquiry (0x0110) is answered (0x0111) with its number, except
 * a retransmission of the number just answered, which gets the sequence-number error
 * (0x0200, 0F 01), as the protocol's delivery-confirmation table has it.
 * TCP: raw VISCA bytes, one connection at a time, accepted again after a hang-up.
 * Faults: every drop_every-th datagram lost, received and sent (counted apart); one stale reply (an old
 * number, focus and zoom swapped) before the next real one; a garbage datagram or burst
 * before every garbage_every-th reply; every late_every-th reply late_ms late; error
 * replies; no lens block inquiry; TCP: hang up after every hangup_after inquiries.
 */
#ifndef ZCFW_TEST_VISCA_NET_SIM_H
#define ZCFW_TEST_VISCA_NET_SIM_H

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#ifndef NETSIM_ASSERT
#define NETSIM_ASSERT(x) assert_true(x)
#endif

typedef struct netsim {
    int tcp;                 /* 0 UDP, 1 TCP */
    int fd, conn;            /* UDP socket or TCP listener; TCP connection (-1 none) */
    unsigned port;
    char spec[64];           /* "udp:127.0.0.1:PORT" / "tcp:127.0.0.1:PORT" */
    pthread_t thread;
    pthread_mutex_t lock;
    int stop;
    uint16_t zoom, focus, iris;
    int no_block, error_code;
    int drop_every, stale_once, garbage_every, late_every, late_ms, hangup_after;
    int silent;              /* answer nothing */
    uint32_t last_seq;
    int have_last;
    int datagrams, datagrams_out, inquiries, resets, dropped, seq_errors, replies, hangups;
    struct sockaddr_in peer;
    socklen_t peerlen;
} netsim;

static void netsim_sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Count a datagram received (out 0) or sent (out 1); 1 if this one is lost: every
 * drop_every-th in each direction. Lock held. */
static int netsim_lost(netsim *s, int out)
{
    int n = out ? ++s->datagrams_out : ++s->datagrams;
    if (s->drop_every > 0 && n % s->drop_every == 0) {
        s->dropped++;
        return 1;
    }
    return 0;
}

static void netsim_send_udp(netsim *s, unsigned type, uint32_t seq, const uint8_t *pl, size_t n)
{
    uint8_t d[64];
    d[0] = (uint8_t)(type >> 8);
    d[1] = (uint8_t)type;
    d[2] = (uint8_t)(n >> 8);
    d[3] = (uint8_t)n;
    d[4] = (uint8_t)(seq >> 24);
    d[5] = (uint8_t)(seq >> 16);
    d[6] = (uint8_t)(seq >> 8);
    d[7] = (uint8_t)seq;
    memcpy(d + 8, pl, n);
    if (!netsim_lost(s, 1))
        (void)sendto(s->fd, d, 8 + n, 0, (struct sockaddr *)&s->peer, s->peerlen);
}

static void netsim_udp_datagram(netsim *s, const uint8_t *d, size_t n)
{
    uint8_t out[64];
    unsigned type;
    size_t len, k;
    uint32_t seq;
    int late = 0;
    pthread_mutex_lock(&s->lock);
    if (netsim_lost(s, 0) || n < 9) {
        pthread_mutex_unlock(&s->lock);
        return;
    }
    type = ((unsigned)d[0] << 8) | d[1];
    len = ((size_t)d[2] << 8) | d[3];
    seq = ((uint32_t)d[4] << 24) | ((uint32_t)d[5] << 16) | ((uint32_t)d[6] << 8) | d[7];
    if (len != n - 8) {
        pthread_mutex_unlock(&s->lock);
        return;
    }
    if (type == 0x0200 && len == 1 && d[8] == 0x01) { /* RESET */
        static const uint8_t ack = 0x01;
        s->resets++;
        s->have_last = 0;
        netsim_send_udp(s, 0x0201, seq, &ack, 1);
        pthread_mutex_unlock(&s->lock);
        return;
    }
    if (type != 0x0110 || s->silent) {
        pthread_mutex_unlock(&s->lock);
        return;
    }
    s->inquiries++;
    if (s->have_last && seq == s->last_seq) { /* already performed: its reply was lost */
        static const uint8_t e[2] = {0x0F, 0x01};
        s->seq_errors++;
        netsim_send_udp(s, 0x0200, seq, e, 2);
        pthread_mutex_unlock(&s->lock);
        return;
    }
    s->last_seq = seq;
    s->have_last = 1;
    if (s->error_code) {
        out[0] = (uint8_t)(((d[8] & 7u) + 8u) << 4);
        out[1] = 0x60;
        out[2] = (uint8_t)s->error_code;
        out[3] = 0xFF;
        k = 4;
    } else {
        k = sim_answer(s->zoom, s->focus, s->iris, s->no_block, 0, d + 8, len, out);
    }
    s->replies++;
    if (s->late_every > 0 && s->replies % s->late_every == 0)
        late = s->late_ms;
    if (s->stale_once) { /* an old number, with the values swapped: must be ignored */
        uint8_t st[64];
        size_t sk = sim_answer(s->focus, s->zoom, s->iris, s->no_block, 0, d + 8, len, st);
        s->stale_once = 0;
        netsim_send_udp(s, 0x0111, seq - 7u, st, sk);
    }
    if (s->garbage_every > 0 && s->replies % s->garbage_every == 0) {
        static const uint8_t g1[] = {0x01, 0x11, 0x00, 0x09, 0, 0, 0, 0, 0x90, 0x50, 0xFF};
        static const uint8_t g2[] = {0xDE, 0xAD};
        uint8_t g3[16];
        memcpy(g3, d, 8); /* our number, a payload length that lies */
        g3[0] = 0x01;
        g3[1] = 0x11;
        g3[3] = 0x0C;
        g3[8] = 0x90;
        g3[9] = 0x50;
        g3[10] = 0xFF;
        (void)sendto(s->fd, g1, sizeof g1, 0, (struct sockaddr *)&s->peer, s->peerlen);
        (void)sendto(s->fd, g2, sizeof g2, 0, (struct sockaddr *)&s->peer, s->peerlen);
        (void)sendto(s->fd, g3, 11, 0, (struct sockaddr *)&s->peer, s->peerlen);
    }
    pthread_mutex_unlock(&s->lock);
    if (late > 0)
        netsim_sleep_ms(late);
    pthread_mutex_lock(&s->lock);
    netsim_send_udp(s, 0x0111, seq, out, k);
    pthread_mutex_unlock(&s->lock);
}

static void netsim_tcp_packet(netsim *s, const uint8_t *pkt, size_t n)
{
    uint8_t out[64];
    size_t k;
    int late = 0, hang = 0;
    pthread_mutex_lock(&s->lock);
    s->inquiries++;
    if (s->silent) {
        pthread_mutex_unlock(&s->lock);
        return;
    }
    if (s->error_code) {
        out[0] = (uint8_t)(((pkt[0] & 7u) + 8u) << 4);
        out[1] = 0x60;
        out[2] = (uint8_t)s->error_code;
        out[3] = 0xFF;
        k = 4;
    } else {
        k = sim_answer(s->zoom, s->focus, s->iris, s->no_block, 0, pkt, n, out);
    }
    s->replies++;
    if (s->late_every > 0 && s->replies % s->late_every == 0)
        late = s->late_ms;
    if (s->hangup_after > 0 && s->inquiries % s->hangup_after == 0)
        hang = 1;
    if (s->garbage_every > 0 && s->replies % s->garbage_every == 0) {
        static const uint8_t g[] = {0x00, 0x13, 0xFF, 0xA0, 0x50, 0x01, 0x02, 0x03, 0x04, 0xFF};
        (void)send(s->conn, g, sizeof g, MSG_NOSIGNAL);
    }
    pthread_mutex_unlock(&s->lock);
    if (late > 0)
        netsim_sleep_ms(late);
    if (hang) { /* the camera's bridge drops the connection instead of answering */
        pthread_mutex_lock(&s->lock);
        s->hangups++;
        pthread_mutex_unlock(&s->lock);
        close(s->conn);
        s->conn = -1;
        return;
    }
    (void)send(s->conn, out, k, MSG_NOSIGNAL);
}

static void *netsim_main(void *arg)
{
    netsim *s = arg;
    uint8_t buf[512], pkt[32];
    size_t pn = 0;
    for (;;) {
        struct pollfd p[2];
        int np = 1;
        pthread_mutex_lock(&s->lock);
        int stop = s->stop;
        pthread_mutex_unlock(&s->lock);
        if (stop)
            break;
        p[0].fd = s->fd;
        p[0].events = POLLIN;
        p[0].revents = 0;
        if (s->tcp && s->conn >= 0) {
            p[1].fd = s->conn;
            p[1].events = POLLIN;
            p[1].revents = 0;
            np = 2;
        }
        if (poll(p, (nfds_t)np, 10) <= 0)
            continue;
        if (!s->tcp) {
            s->peerlen = sizeof s->peer;
            ssize_t r = recvfrom(s->fd, buf, sizeof buf, 0, (struct sockaddr *)&s->peer,
                                 &s->peerlen);
            if (r > 0)
                netsim_udp_datagram(s, buf, (size_t)r);
            continue;
        }
        if (p[0].revents & POLLIN) {
            int c = accept(s->fd, NULL, NULL);
            if (c >= 0) {
                if (s->conn >= 0)
                    close(s->conn);
                s->conn = c;
                pn = 0;
            }
        }
        if (np == 2 && (p[1].revents & (POLLIN | POLLHUP | POLLERR))) {
            ssize_t r = recv(s->conn, buf, sizeof buf, 0);
            if (r <= 0) {
                close(s->conn);
                s->conn = -1;
                continue;
            }
            for (ssize_t i = 0; i < r && s->conn >= 0; i++) {
                if (pn < sizeof pkt)
                    pkt[pn++] = buf[i];
                if (buf[i] == 0xFF) {
                    netsim_tcp_packet(s, pkt, pn);
                    pn = 0;
                }
            }
        }
    }
    return NULL;
}

/* Start a camera on 127.0.0.1, an ephemeral port; tcp selects the raw TCP stream. */
static netsim *netsim_start(int tcp)
{
    netsim *s = calloc(1, sizeof *s);
    struct sockaddr_in a;
    socklen_t al = sizeof a;
    NETSIM_ASSERT(s != NULL);
    s->tcp = tcp;
    s->conn = -1;
    s->zoom = 0x1A2B;
    s->focus = 0xC0DE;
    s->iris = 0x11;
    pthread_mutex_init(&s->lock, NULL);
    s->fd = socket(AF_INET, tcp ? SOCK_STREAM : SOCK_DGRAM, 0);
    NETSIM_ASSERT(s->fd >= 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    NETSIM_ASSERT(bind(s->fd, (struct sockaddr *)&a, sizeof a) == 0);
    NETSIM_ASSERT(getsockname(s->fd, (struct sockaddr *)&a, &al) == 0);
    if (tcp)
        NETSIM_ASSERT(listen(s->fd, 4) == 0);
    s->port = ntohs(a.sin_port);
    snprintf(s->spec, sizeof s->spec, "%s:127.0.0.1:%u", tcp ? "tcp" : "udp", s->port);
    pthread_create(&s->thread, NULL, netsim_main, s);
    return s;
}

static void netsim_stop(netsim *s)
{
    pthread_mutex_lock(&s->lock);
    s->stop = 1;
    pthread_mutex_unlock(&s->lock);
    pthread_join(s->thread, NULL);
    if (s->conn >= 0)
        close(s->conn);
    close(s->fd);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

/* Set an int field under the lock. */
#define NETSIM_SET(s, field, v)                                                              \
    do {                                                                                     \
        pthread_mutex_lock(&(s)->lock);                                                      \
        (s)->field = (v);                                                                    \
        pthread_mutex_unlock(&(s)->lock);                                                    \
    } while (0)

#endif /* ZCFW_TEST_VISCA_NET_SIM_H */
