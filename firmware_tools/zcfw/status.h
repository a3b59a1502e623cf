/*
 * firmware_tools status codes.
 *
 * Every zcfw_ function returns an int: 0 (ZCFW_OK) on success, a negative ZCFW_ERR_* on
 * failure, a positive ZCFW_WARN_* when a result was produced with a caveat. The range
 * -100..-199 keeps these apart from libzoomcal's ZC_ERR_* codes.
 */
#ifndef ZCFW_STATUS_H
#define ZCFW_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

enum zcfw_status {
    ZCFW_OK = 0,

    ZCFW_ERR_INVAL = -100,     /* NULL pointer, value out of range, bad configuration */
    ZCFW_ERR_NOSPACE = -101,   /* caller-owned buffer too small */
    ZCFW_ERR_SYNTAX = -102,    /* text input (CSV, number) malformed */
    ZCFW_ERR_PROTOCOL = -103,  /* a VISCA message that is not a valid reply */
    ZCFW_ERR_NOTPOS = -104,    /* a valid reply that does not carry a position */
    ZCFW_ERR_VISCA = -105,     /* the camera answered with a VISCA error reply */
    ZCFW_ERR_TIMEOUT = -110,   /* no (complete) answer within the time limit */
    ZCFW_ERR_HANGUP = -111,    /* the device hung up (serial line closed, USB unplugged) */
    ZCFW_ERR_IO = -112,        /* other read/write/ioctl failure; errno is kept by the caller */
    ZCFW_ERR_NODEV = -113,     /* no such device (chip, line, tty, video node) */
    ZCFW_ERR_BUSY = -114,      /* the device or line is held by another consumer */
    ZCFW_ERR_PERM = -115,      /* no permission to open the device */
    ZCFW_ERR_FORMAT = -116,    /* the device refused the requested format or mode */
    ZCFW_ERR_OVERFLOW = -117,  /* a counter or accumulator would overflow */

    ZCFW_WARN_CLAMPED = 1      /* position outside the end stops, clamped to [0, 1] */
};

/* A short, static, English description of a status code (never NULL). */
const char *zcfw_status_str(int status);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_STATUS_H */
