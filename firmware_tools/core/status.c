/* Descriptions of firmware_tools status codes (freestanding: string literals only). */
#include "zcfw/status.h"

const char *zcfw_status_str(int status)
{
    switch (status) {
    case ZCFW_OK: return "ok";
    case ZCFW_ERR_INVAL: return "invalid argument or configuration";
    case ZCFW_ERR_NOSPACE: return "buffer too small";
    case ZCFW_ERR_SYNTAX: return "malformed text";
    case ZCFW_ERR_PROTOCOL: return "not a valid VISCA reply";
    case ZCFW_ERR_NOTPOS: return "VISCA reply carries no position";
    case ZCFW_ERR_VISCA: return "camera returned a VISCA error";
    case ZCFW_ERR_TIMEOUT: return "timed out waiting for the device";
    case ZCFW_ERR_HANGUP: return "device hung up";
    case ZCFW_ERR_IO: return "I/O error";
    case ZCFW_ERR_NODEV: return "no such device";
    case ZCFW_ERR_BUSY: return "device or line busy";
    case ZCFW_ERR_PERM: return "permission denied";
    case ZCFW_ERR_FORMAT: return "device refused the requested format";
    case ZCFW_ERR_OVERFLOW: return "counter overflow";
    case ZCFW_WARN_CLAMPED: return "warning: position outside the end stops, clamped";
    default: return status < 0 ? "unknown error" : "unknown warning";
    }
}
