/*
 * zoomcal status codes.
 *
 * Every public function of libzoomcal returns an int: 0 (ZC_OK) on success, a negative
 * ZC_ERR_* on failure (outputs are then left untouched), a positive ZC_WARN_* when the
 * result was produced but carries a caveat the caller must see (e.g. a clamped lookup).
 */
#ifndef ZOOMCAL_STATUS_H
#define ZOOMCAL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum zc_status {
    ZC_OK = 0,

    /* Errors (negative). */
    ZC_ERR_INVAL = -1,      /* NULL pointer, NaN/Inf input, r0 <= 0, fx/fy <= 0, bad size */
    ZC_ERR_BEHIND = -2,     /* world point on or behind the camera plane (N.z >= 0) */
    ZC_ERR_NOCONV = -3,     /* distortion inversion did not converge: not invertible there */
    ZC_ERR_NOSPACE = -4,    /* a caller-owned buffer is too small */
    ZC_ERR_MAGIC = -10,     /* table: wrong magic bytes */
    ZC_ERR_VERSION = -11,   /* table: unsupported format version */
    ZC_ERR_TRUNCATED = -12, /* table: a length or offset points outside the buffer */
    ZC_ERR_SIZE = -13,      /* table: sizes inconsistent or overflowing */
    ZC_ERR_AXIS = -14,      /* table: axis not finite or not strictly increasing */
    ZC_ERR_VALUE = -15,     /* table: a stored value is not finite */
    ZC_ERR_CRC = -16,       /* table: CRC-32 mismatch */
    ZC_ERR_ALIGN = -17,     /* table: buffer not aligned for in-place reading */
    ZC_ERR_CHANNEL = -18,   /* table: no such channel, or a bad channel descriptor */
    ZC_ERR_BYTEORDER = -19, /* table: stored in a byte order this machine does not read */
    ZC_ERR_NOSIGMA = -20,   /* table: the channel has no node sigmas */

    /* Warnings (positive). */
    ZC_WARN_CLAMPED = 1     /* input outside the calibrated range, clamped to the edge */
} zc_status;

/* A short, static, English description of a status code (never NULL). */
const char *zc_status_str(int status);

#ifdef __cplusplus
}
#endif

#endif /* ZOOMCAL_STATUS_H */
