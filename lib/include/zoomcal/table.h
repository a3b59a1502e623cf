/*
 * zoomcal zoom/focus tables: lookup of calibrated parameters at any motor setting.
 *
 * The paper calibrates at a grid of zoom x focus motor settings and interpolates in between
 * (Li & Lavest 1995, section 6.2.1, Table 10, Figs. 18-20). A table image (`.zct`, specified
 * in tables/FORMAT.md) holds, per named channel (fx, fy, x0, a1, ... or any other name) and
 * per grid node, the value and its three Hermite derivatives; lookup evaluates the bicubic
 * Hermite patch of the cell that contains the setting.
 *
 * Axes: zoom and focus are motor settings in the units the table's builder was given (encoder
 * counts, motor steps), each strictly increasing and not necessarily evenly spaced. A table
 * with one zoom node or one focus node is a 1-D table (a single curve); one node on both axes
 * is a constant.
 *
 * Interpolation (per cell [z_i, z_i+1] x [f_j, f_j+1], h = z_i+1 - z_i, k = f_j+1 - f_j,
 * t = (zoom - z_i)/h, u = (focus - f_j)/k, cubic Hermite basis
 *   H0(s) = 2s^3 - 3s^2 + 1,  H1(s) = -2s^3 + 3s^2,  K0(s) = s^3 - 2s^2 + s,  K1(s) = s^3 - s^2):
 *   g(zoom, focus) = sum over the 4 corners (a, b) in {0,1}^2 of
 *       Ha(t) Hb(u) g_ab + h Ka(t) Hb(u) gz_ab + k Ha(t) Kb(u) gf_ab + h k Ka(t) Kb(u) gzf_ab
 * (16 terms), where g, gz = dg/dzoom, gf = dg/dfocus, gzf = d2g/dzoom dfocus are the stored
 * node data in the channel's space. In ZC_TABLE_SPACE_VALUE the result is g; in
 * ZC_TABLE_SPACE_LOG the stored g is ln(value) and the result is exp(g) (always > 0).
 * The patch reproduces node values exactly and is C1 across cell borders. On a 1-D table the
 * degenerate axis contributes nothing (its t or u is 0 and its derivatives are ignored).
 *
 * Outside the axes the setting is clamped to the nearest edge, the edge value is returned and
 * the status is ZC_WARN_CLAMPED (> 0): the table never extrapolates silently. A NaN or
 * infinite zoom or focus is ZC_ERR_INVAL.
 *
 * Memory: a zc_table is a view over the caller's const buffer. zc_table_open validates the
 * image in place; nothing here copies, allocates, uses stdio or global mutable state. The
 * buffer must stay valid and unchanged while the zc_table is used.
 *
 * Storage and precision: the file stores IEEE-754 binary64 (double), little-endian, 8-byte
 * aligned, on every target. With -DZC_REAL_FLOAT the stored doubles are converted to float as
 * they are read (zc_table_open then also rejects stored numbers beyond float range).
 *
 * Errors: every function returns 0 (ZC_OK), a negative ZC_ERR_* or a positive ZC_WARN_*;
 * on error no output is written.
 */
#ifndef ZOOMCAL_TABLE_H
#define ZOOMCAL_TABLE_H

#include <stddef.h>
#include <stdint.h>
#include "zoomcal/status.h"
#include "zoomcal/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Format constants (tables/FORMAT.md). */
#define ZC_TABLE_MAGIC "ZCTABLE\032"   /* 8 bytes at offset 0 (the terminating NUL is not stored) */
#define ZC_TABLE_MAGIC_SIZE 8
#define ZC_TABLE_VERSION 2u            /* the newest version; this library reads 1 and 2.
                                          zc_table_encode writes 1; `zoomcal table build`
                                          writes 2 (1 plus interpolation-error estimates) */
#define ZC_TABLE_ALIGN 8               /* required alignment of the buffer, bytes */
#define ZC_TABLE_HEADER_SIZE 72        /* bytes of the fixed header */
#define ZC_TABLE_CHANNEL_DESC_SIZE 24  /* bytes per channel descriptor */
#define ZC_TABLE_NAME_SIZE 16          /* channel name field: up to 15 characters + NUL */
#define ZC_TABLE_MAX_CHANNELS 64       /* most channels in one table */
#define ZC_TABLE_NODE_WORDS 4          /* doubles per node and channel: g, dg/dz, dg/df, d2g/dzdf */
#define ZC_TABLE_NO_SIGMA 0xFFFFFFFFu  /* sigma slot of a channel without sigma */
#define ZC_TABLE_BYTE_ORDER_CHECK 1.5  /* double stored at offset 40: detects a foreign byte order */

/* Interpolation space of a channel. */
typedef enum zc_table_space {
    ZC_TABLE_SPACE_VALUE = 0, /* nodes hold the value itself */
    ZC_TABLE_SPACE_LOG = 1    /* nodes hold ln(value); for strictly positive channels (fx, fy) */
} zc_table_space;

/* Fields of zc_intrinsics that zc_table_lookup can take from a channel of the same name. */
enum zc_table_field {
    ZC_TABLE_FIELD_X0 = 0,
    ZC_TABLE_FIELD_Y0,
    ZC_TABLE_FIELD_FX,
    ZC_TABLE_FIELD_FY,
    ZC_TABLE_FIELD_A1,
    ZC_TABLE_FIELD_A2,
    ZC_TABLE_FIELD_A3,
    ZC_TABLE_FIELD_P1,
    ZC_TABLE_FIELD_P2,
    ZC_TABLE_FIELD_P3,
    ZC_TABLE_N_FIELDS
};
#define ZC_TABLE_FIELD_BIT(field) (1u << (field))

/*
 * A validated table: a read-only view into the caller's buffer, filled by zc_table_open.
 * Treat every member as private and read-only; use the functions below. The pointers point
 * into the buffer given to zc_table_open.
 */
typedef struct zc_table {
    const unsigned char *image;   /* start of the table image (the caller's buffer) */
    size_t size;                  /* bytes of the image (its header's total size) */
    uint32_t n_zoom, n_focus;     /* axis lengths, >= 1 */
    uint32_t n_channels;          /* 1 .. ZC_TABLE_MAX_CHANNELS */
    uint32_t n_sigma;             /* channels with node sigmas, 0 .. n_channels */
    uint32_t n_interp;            /* channels with interpolation-error estimates: 0 or n_channels
                                     (v2; stored as sigma slots n_sigma .. n_sigma + n_interp - 1) */
    const double *zoom;           /* n_zoom zoom settings, strictly increasing */
    const double *focus;          /* n_focus focus settings, strictly increasing */
    const unsigned char *channels; /* n_channels descriptors of ZC_TABLE_CHANNEL_DESC_SIZE bytes */
    const double *nodes;          /* [channel][zoom][focus][ZC_TABLE_NODE_WORDS] */
    const double *sigma;          /* [slot][zoom][focus], NULL when n_sigma + n_interp == 0 */
    const char *provenance;       /* NUL-terminated UTF-8 text */
    size_t provenance_len;        /* strlen(provenance) */
    zc_real image_width, image_height; /* pixels (0 when the builder was not told) */
    zc_real r0;                   /* radius of zero radial distortion, pixels, > 0 */
    signed char field_channel[ZC_TABLE_N_FIELDS]; /* channel of each zc_intrinsics field, or -1 */
} zc_table;

/*
 * Validate a table image in place and make `t` a view over it. Nothing is copied.
 * `buf` must be ZC_TABLE_ALIGN-aligned and hold `len` bytes; bytes after the image's own
 * total size are ignored. Checks, in this order, each with its own error:
 *   ZC_ERR_INVAL      t or buf NULL
 *   ZC_ERR_ALIGN      buf not 8-byte aligned
 *   ZC_ERR_TRUNCATED  len smaller than the fixed header
 *   ZC_ERR_MAGIC      first 8 bytes are not ZC_TABLE_MAGIC
 *   ZC_ERR_VERSION    version is neither 1 nor 2 (ZC_TABLE_VERSION)
 *   ZC_ERR_BYTEORDER  the byte-order check double does not read as 1.5 on this machine
 *   ZC_ERR_SIZE       axis or channel counts zero or too large, more sigma slots than
 *                     channels, an interpolation-error count (v2) other than 0 or the
 *                     channel count, provenance size not a positive multiple of 8, reserved or
 *                     padding fields not zero, or the header's total size not equal to the
 *                     sum of the sections (all computed without integer overflow)
 *   ZC_ERR_TRUNCATED  len smaller than the header's total size
 *   ZC_ERR_CRC        CRC-32 of the image does not match its stored CRC
 *   ZC_ERR_AXIS       an axis value or step not finite, or the axis not strictly increasing
 *                     (in the float build: also after conversion to float)
 *   ZC_ERR_VALUE      r0 <= 0, image size negative, a node value, derivative, sigma or
 *                     interpolation error not finite (or beyond float range in the float
 *                     build), a sigma or interpolation error < 0,
 *                     provenance not NUL-terminated and zero-padded within its section
 *   ZC_ERR_CHANNEL    a channel name empty, too long, not NUL-padded, not [A-Za-z0-9_] or
 *                     duplicated; an unknown space; sigma slots not 0, 1, ... in channel order
 * On error `t` is not written.
 */
int zc_table_open(zc_table *t, const void *buf, size_t len);

/*
 * Value of one channel at a motor setting (zoom, focus) in the axes' units, in the channel's
 * units (pixels for fx, ...). Returns ZC_OK, or ZC_WARN_CLAMPED when zoom or focus was outside
 * its axis and was clamped to the edge (on a 1-D table: when the setting of the degenerate axis
 * differs from its single node). ZC_ERR_INVAL for NULL pointers or a non-finite zoom or focus;
 * ZC_ERR_CHANNEL for a channel index outside 0 .. n_channels-1; ZC_ERR_VALUE if the result
 * is not finite (an overflow: only with extreme stored numbers, or beyond float range in the
 * float build), or if the channel is named fx or fy (a focal length, pixels) and its value
 * is <= 0.
 */
int zc_table_eval(const zc_table *t, int channel, zc_real zoom, zc_real focus, zc_real *value);

/*
 * All channels at once, values[c] for channel c (the cell and basis are computed once, so this
 * is the fast path for many channels). `n_values` is the length of `values`: ZC_ERR_NOSPACE if
 * it is smaller than the table's channel count. Status and errors as zc_table_eval.
 */
int zc_table_eval_all(const zc_table *t, zc_real zoom, zc_real focus, zc_real *values,
                      size_t n_values);

/*
 * Intrinsics at a motor setting. The fields x0, y0, fx, fy, a1, a2, a3, p1, p2, p3 come from
 * the channels of those exact names; r0 comes from the table header. A field without a channel
 * gets a documented default:
 *   fx, fy   the other one (square pixels, the paper's pixel ratio 0.9999); if the table has
 *            neither, ZC_ERR_CHANNEL
 *   x0, y0   the image centre ((width - 1)/2, (height - 1)/2) from the header; if the header's
 *            image size is 0 (unknown), ZC_ERR_CHANNEL
 *   a1..p3   0 (no distortion term)
 * zc_table_lookup_fields tells which fields came from channels. Status and other errors as
 * zc_table_eval; the result also passes zc_intrinsics_check (else ZC_ERR_VALUE, e.g. a value
 * channel named fx interpolating to <= 0).
 */
int zc_table_lookup(const zc_table *t, zc_real zoom, zc_real focus, zc_intrinsics *out);

/*
 * Which zc_intrinsics fields zc_table_lookup takes from channels: bit ZC_TABLE_FIELD_BIT(f)
 * of *mask is set when field f has a channel. ZC_ERR_INVAL for NULL pointers.
 */
int zc_table_lookup_fields(const zc_table *t, unsigned *mask);

/*
 * Standard deviation of a channel at a motor setting, by bilinear interpolation of the node
 * sigmas (in the channel's units, not its interpolation space). Clamping and errors as
 * zc_table_eval (ZC_ERR_VALUE if the result is not finite); ZC_ERR_NOSIGMA when the table
 * stores no sigma for that channel.
 */
int zc_table_sigma(const zc_table *t, int channel, zc_real zoom, zc_real focus, zc_real *sigma);

/*
 * Estimated interpolation error of a channel at a motor setting: the builder's prediction of
 * |looked-up value - true value| there that comes from interpolating between the calibrated
 * settings (not the calibration's own noise, which is zc_table_sigma), in the channel's units
 * (pixels for fx, ...; not its interpolation space). 0 at the calibrated settings, largest
 * between them. From the leave-one-out errors the builder measured (tables/FORMAT.md); read
 * as a 1-sigma-like scale: about half of the actual errors are below it. Bilinear in node
 * values stored in the image (v2). Clamping and errors as zc_table_eval (ZC_ERR_VALUE if the
 * result is not finite); ZC_ERR_NOSIGMA when the table has no estimates (a v1 image).
 */
int zc_table_interp_error(const zc_table *t, int channel, zc_real zoom, zc_real focus,
                          zc_real *error);

/*
 * Index of the channel called `name` (exact, case-sensitive match). ZC_ERR_CHANNEL when there
 * is none, ZC_ERR_INVAL for NULL pointers.
 */
int zc_table_channel(const zc_table *t, const char *name, int *channel);

/*
 * Description of channel `channel`: its NUL-terminated name (pointing into the table image),
 * its interpolation space and whether it has node sigmas (1) or not (0). Any output pointer may
 * be NULL. ZC_ERR_CHANNEL for an index out of range, ZC_ERR_INVAL for t NULL.
 */
int zc_table_channel_info(const zc_table *t, int channel, const char **name,
                          zc_table_space *space, int *has_sigma);

/*
 * The axes: pointers into the image (doubles, strictly increasing, motor units) and their
 * lengths. Any output pointer may be NULL. ZC_ERR_INVAL for t NULL.
 */
int zc_table_axes(const zc_table *t, const double **zoom, size_t *n_zoom, const double **focus,
                  size_t *n_focus);

/*
 * The provenance text (tool version, date, inputs, the builder's leave-one-out error per
 * channel), NUL-terminated, pointing into the image, and its length without the NUL.
 * `len` may be NULL. ZC_ERR_INVAL for t or text NULL.
 */
int zc_table_provenance(const zc_table *t, const char **text, size_t *len);

/* Description of one channel for zc_table_encode. */
typedef struct zc_table_channel_spec {
    const char *name;      /* 1..15 characters of [A-Za-z0-9_], unique in the table */
    zc_table_space space;  /* the space `nodes` is in */
    const double *nodes;   /* n_zoom * n_focus * ZC_TABLE_NODE_WORDS doubles, layout
                              [zoom][focus][g, dg/dzoom, dg/dfocus, d2g/dzoom dfocus] */
    const double *sigma;   /* n_zoom * n_focus node sigmas [zoom][focus] (channel units, >= 0),
                              or NULL for none */
} zc_table_channel_spec;

/* Everything a table image holds, for zc_table_encode. */
typedef struct zc_table_spec {
    uint32_t n_zoom, n_focus;        /* >= 1 */
    const double *zoom, *focus;      /* axes, strictly increasing, motor units */
    uint32_t n_channels;             /* 1 .. ZC_TABLE_MAX_CHANNELS */
    const zc_table_channel_spec *channels;
    double image_width, image_height; /* pixels, >= 0 (0: unknown) */
    double r0;                       /* pixels, > 0 */
    const char *provenance;          /* NUL-terminated text, or NULL for none */
} zc_table_spec;

/*
 * Serialize a table image (tables/FORMAT.md, little-endian on any host) into the caller's
 * buffer `buf` of `cap` bytes, which must be ZC_TABLE_ALIGN-aligned, and set *size to the
 * image's length. With buf == NULL only *size is computed (cap ignored). The written image is
 * validated with zc_table_open before returning, so an encoded table always opens; any
 * ZC_ERR_* of zc_table_open reports what is wrong with the spec. ZC_ERR_INVAL for NULL spec,
 * size, axes, channels, names or nodes; ZC_ERR_SIZE for counts out of range or an image that
 * would exceed 4 GiB; ZC_ERR_CHANNEL for a name that does not fit; ZC_ERR_NOSPACE when cap is
 * smaller than the image (*size is then still set). On error the contents of buf are
 * unspecified.
 */
int zc_table_encode(const zc_table_spec *spec, void *buf, size_t cap, size_t *size);


/*
 * CRC-32 (IEEE 802.3 / zlib polynomial 0xEDB88320, reflected, initial and final XOR
 * 0xFFFFFFFF) of `len` bytes, continuing from `crc` (pass 0 to start). The table format's
 * checksum. This is a pure function: it returns the CRC, not a status; data may be NULL
 * only when len is 0.
 */
uint32_t zc_crc32(uint32_t crc, const void *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* ZOOMCAL_TABLE_H */
