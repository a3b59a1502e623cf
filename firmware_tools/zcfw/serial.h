/*
 * termios serial port for VISCA cameras and lens controllers (host side, POSIX).
 *
 * Raw 8N1 at 9600, 19200 or 38400 baud, no flow control, CLOCAL (modem lines ignored),
 * opened non-blocking and exclusive (TIOCEXCL and flock); every read and write takes a timeout in
 * milliseconds. A hang-up (the device vanished: USB adapter unplugged, pty master
 * closed) closes the descriptor and reports ZCFW_ERR_HANGUP; zcfw_serial_reopen() tries
 * the same path again. On every error `err` holds a message naming the path.
 */
#ifndef ZCFW_SERIAL_H
#define ZCFW_SERIAL_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct zcfw_serial {
    int fd;            /* -1 while closed */
    unsigned baud;
    char path[256];
    char err[320];     /* last error, "" if none */
} zcfw_serial;

/* Baud rates accepted: 9600, 19200, 38400. */
int zcfw_serial_baud_ok(unsigned baud);

/*
 * Open and configure path. ZCFW_ERR_NODEV (no such file, or not a terminal), ZCFW_ERR_PERM,
 * ZCFW_ERR_BUSY (held exclusively by another process), ZCFW_ERR_INVAL (bad baud),
 * ZCFW_ERR_IO otherwise. s->fd stays -1 on failure.
 */
int zcfw_serial_open(zcfw_serial *s, const char *path, unsigned baud);

/* Close (if open) and open s->path again with s->baud; errors as zcfw_serial_open. */
int zcfw_serial_reopen(zcfw_serial *s);

/* Close; safe on a closed port. */
void zcfw_serial_close(zcfw_serial *s);

/* Discard bytes received but not read (stale replies). */
int zcfw_serial_flush_input(zcfw_serial *s);

/*
 * Write all n bytes within timeout_ms. ZCFW_ERR_TIMEOUT, ZCFW_ERR_HANGUP (port closed),
 * ZCFW_ERR_IO; ZCFW_ERR_HANGUP also when the port is already closed.
 */
int zcfw_serial_write(zcfw_serial *s, const uint8_t *buf, size_t n, int timeout_ms);

/*
 * Wait up to timeout_ms for bytes, then read what is there (1..cap) into buf, *got = count.
 * ZCFW_ERR_TIMEOUT (*got = 0) when none came, ZCFW_ERR_HANGUP (port closed), ZCFW_ERR_IO.
 */
int zcfw_serial_read(zcfw_serial *s, uint8_t *buf, size_t cap, int timeout_ms, size_t *got);

/* Milliseconds of a monotonic clock (for deadlines). */
int64_t zcfw_monotonic_ms(void);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_SERIAL_H */
