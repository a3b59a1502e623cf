/*
 * Network lens sources (host side, POSIX sockets): VISCA over IP on UDP and raw VISCA
 * bytes over TCP.
 *
 * Spelling of a source (the same in every tool: zc-lens --port, zc-monitor --port,
 * zc-capture --lens visca:SOURCE):
 *   udp:HOST[:PORT]   Sony VISCA over IP, PORT 52381 by default
 *   tcp:HOST:PORT     a raw VISCA byte stream (serial-to-Ethernet bridges, some cameras)
 * HOST is a name, an IPv4 address or a bracketed IPv6 address ([::1]). Every call takes a
 * timeout in milliseconds; on every error `err` holds a message naming the source.
 */
#ifndef ZCFW_NET_H
#define ZCFW_NET_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum zcfw_net_kind { ZCFW_NET_UDP = 1, ZCFW_NET_TCP = 2 } zcfw_net_kind;

typedef struct zcfw_net {
    int fd;            /* -1 while closed */
    int kind;          /* zcfw_net_kind */
    char host[256];
    unsigned port;
    char name[300];    /* the source as spelt: "udp:HOST:PORT" */
    char err[400];     /* last error, "" if none */
} zcfw_net;

/*
 * 1 if `spec` names a network source (starts with "udp:" or "tcp:"), else 0 (a tty path).
 */
int zcfw_net_is_spec(const char *spec);

/*
 * Parse "udp:HOST[:PORT]" or "tcp:HOST:PORT" into *kind, host[hcap], *port (1..65535).
 * ZCFW_ERR_INVAL with a message in err[ecap] saying what is wrong.
 */
int zcfw_net_parse(const char *spec, int *kind, char *host, size_t hcap, unsigned *port,
                   char *err, size_t ecap);

/*
 * Resolve and connect (UDP: a connected datagram socket, replies from other peers are
 * not delivered; TCP: connect within timeout_ms, TCP_NODELAY). ZCFW_ERR_INVAL (bad spec),
 * ZCFW_ERR_NODEV (host not found, connection refused), ZCFW_ERR_TIMEOUT (TCP connect),
 * ZCFW_ERR_IO. n->fd stays -1 on failure.
 */
int zcfw_net_open(zcfw_net *n, const char *spec, int timeout_ms);

/* Close (if open) and connect again to the same source; errors as zcfw_net_open. */
int zcfw_net_reopen(zcfw_net *n, int timeout_ms);

/* Close; safe on a closed source. */
void zcfw_net_close(zcfw_net *n);

/* Discard whatever was received and not read (datagrams or stream bytes). */
int zcfw_net_flush_input(zcfw_net *n);

/*
 * Send buf[len] (UDP: one datagram) within timeout_ms. ZCFW_ERR_TIMEOUT, ZCFW_ERR_HANGUP
 * (TCP peer closed or reset; also when already closed), ZCFW_ERR_IO.
 */
int zcfw_net_send(zcfw_net *n, const uint8_t *buf, size_t len, int timeout_ms);

/*
 * Wait up to timeout_ms, then receive (UDP: one datagram, truncated to cap; TCP: the
 * bytes there, 1..cap) into buf, *got = count. ZCFW_ERR_TIMEOUT (*got = 0) when nothing
 * came, ZCFW_ERR_HANGUP (TCP closed by the peer), ZCFW_ERR_IO. UDP: an ICMP "port
 * unreachable" (no camera listening) is not an error, the wait goes on.
 */
int zcfw_net_recv(zcfw_net *n, uint8_t *buf, size_t cap, int timeout_ms, size_t *got);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_NET_H */
