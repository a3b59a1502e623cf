/* Descriptions of zoomcal status codes. */
#include "zoomcal/status.h"

const char *zc_status_str(int status)
{
    switch (status) {
    case ZC_OK: return "ok";
    case ZC_ERR_INVAL: return "invalid argument (NULL, NaN/Inf, or out of range)";
    case ZC_ERR_BEHIND: return "point on or behind the camera plane";
    case ZC_ERR_NOCONV: return "distortion inversion did not converge (not invertible there)";
    case ZC_ERR_NOSPACE: return "buffer too small";
    case ZC_ERR_MAGIC: return "table: bad magic";
    case ZC_ERR_VERSION: return "table: unsupported version";
    case ZC_ERR_TRUNCATED: return "table: truncated (a length or offset lies outside the buffer)";
    case ZC_ERR_SIZE: return "table: inconsistent sizes";
    case ZC_ERR_AXIS: return "table: axis not finite or not strictly increasing";
    case ZC_ERR_VALUE: return "table: non-finite value";
    case ZC_ERR_CRC: return "table: CRC-32 mismatch";
    case ZC_ERR_ALIGN: return "table: buffer misaligned";
    case ZC_ERR_CHANNEL: return "table: no such channel, or a bad channel descriptor";
    case ZC_ERR_BYTEORDER: return "table: byte order differs from this machine's";
    case ZC_ERR_NOSIGMA: return "table: no sigma stored for this channel";
    case ZC_WARN_CLAMPED: return "warning: outside the calibrated range, clamped to the edge";
    default: return status < 0 ? "unknown error" : "unknown warning";
    }
}
