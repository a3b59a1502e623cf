/*
 * Files the firmware tools write and read (host side, stdio): 16-bit PGM images, the
 * capture manifest (zcfw/manifest.h rows) and the axis config (zcfw/axes_config.h rows).
 * Every function returns a zcfw status and, on failure, a message naming the file (and
 * line) in err[cap].
 */
#ifndef ZCFW_FILES_H
#define ZCFW_FILES_H

#include <stddef.h>
#include <stdint.h>
#include "zcfw/axes_config.h"
#include "zcfw/manifest.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Binary PGM (P5), maxval 65535, big-endian samples, top row first as every image file
 * stores it (in the paper's pixel system o-xy, y up, row j is y = (H - 1) - j; see
 * docs/model.md). ZCFW_ERR_IO, the file removed, on failure.
 */
int zcfw_write_pgm16(const char *path, uint32_t width, uint32_t height, const uint16_t *px,
                     char *err, size_t cap);

/*
 * Append a row to DIR/captures.csv, writing the header first if the file is new or
 * empty. ZCFW_ERR_SYNTAX if an existing file does not start with the header,
 * ZCFW_ERR_INVAL for a row the reader would refuse, ZCFW_ERR_IO.
 */
int zcfw_manifest_append(const char *dir, const zcfw_manifest_row *row, char *err, size_t cap);

/*
 * Read an axis config: axes[i] and has[i] set for each axis listed (a later row for the
 * same axis replaces an earlier one). ZCFW_ERR_IO (cannot open), ZCFW_ERR_SYNTAX with
 * "FILE:LINE: what" in err.
 */
int zcfw_axes_load(const char *path, zcfw_axis axes[ZCFW_AXIS_COUNT],
                   uint8_t has[ZCFW_AXIS_COUNT], char *err, size_t cap);

/* Write the header and one row per axis with has[i] set (and a range). ZCFW_ERR_IO. */
int zcfw_axes_save(const char *path, const zcfw_axis axes[ZCFW_AXIS_COUNT],
                   const uint8_t has[ZCFW_AXIS_COUNT], char *err, size_t cap);

#ifdef __cplusplus
}
#endif

#endif /* ZCFW_FILES_H */
