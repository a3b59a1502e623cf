/*
 * zoomcal image undistortion in bounded memory: observed (distorted) grey image -> ideal
 * (distortion-free) image, band of rows by band of rows, with caller-owned working memory
 * of O(output width) bytes. No heap, no stdio, no globals.
 *
 * Geometry (see zoomcal/model.h and docs/model.md)
 *   Images are stored top row first: row j, column i of an image of height H is the pixel
 *   o-xy point (x, y) = (i, (H - 1) - j), y up, pixel centres at integers.
 *   An output pixel (u, v) of the output camera `dst_cam` (ideal, no distortion) views the
 *   same ray as the ideal source pixel
 *       xu = src.x0 + (src.fx / dst.fx) (u - dst.x0),   yu = src.y0 + (src.fy / dst.fy) (v - dst.y0)
 *   (both cameras share the optical centre and orientation), whose observed position is
 *       (x, y) = zc_distort_point(src, xu, yu)             (inverse of eq. 5-8's distortion).
 *   The output pixel is the source image bilinearly sampled at (x, y); source pixels
 *   outside the image count as the constant `outside`, so output pixels whose 2 x 2
 *   neighbourhood lies partly outside blend towards it and those wholly outside equal it.
 *
 * Method
 *   (x, y) is computed exactly (zc_distort_point's equation, solved by Newton) on a square
 *   grid of nodes every `step` output pixels. In between, positions are interpolated with
 *   curvature correction: bilinear between the four corners of a grid cell minus
 *   u(1-u)/2 and v(1-v)/2 times the second differences of the nodes along x and along y
 *   (averaged over the two neighbouring nodes), which is exact for quadratic mappings; the
 *   error left is of third order in the step. Along a row this is a quadratic in the pixel
 *   index, stepped by forward differences in 64-bit fixed point; the sampler rounds
 *   positions to 1/256 px. zc_remap_init chooses the largest step in
 *   ZC_REMAP_MAX_STEP..ZC_REMAP_MIN_STEP (powers of two) that leaves at least 4 cells across
 *   and down the region (but the smallest step) and for which the interpolation
 *   error of the positions the sampler uses (1/256 px rounding included), measured against
 *   the exact model at probe points of about 8 spread grid cells (both ends included) of
 *   5 spread rows of cells (first and last included: the corners of the region, where a
 *   polynomial lens curves most) and on the region's first and last rows and columns
 *   (where edge cells extrapolate their curvature), is at most ZC_REMAP_PROBE_TOL_PX. The total
 *   coordinate error stays within 0.02 px (tests/lib/test_remap.c measures it at every
 *   pixel) wherever it
 *   matters: points whose exact and interpolated positions both sample nothing of the
 *   source (more than a pixel outside it) are the constant either way and are not probed.
 *   Four rows of grid nodes are held in working memory, and per node column the
 *   curvature terms of the current cell row.
 *   Cells the grid cannot represent are not interpolated: a cell with an invalid node
 *   (zc_distort_point fails, e.g. beyond the lens's fold, or a position beyond 16000 px),
 *   a cell whose nodes lie more than 8 source px per output px apart down or across (an
 *   output camera far wider than the lens), one whose third differences (from the
 *   neighbouring nodes) bound the interpolation error above 0.0085 px down or across, or
 *   an edge cell (a neighbouring node on one side only, where no third difference exists)
 *   whose one second difference there exceeds 17 px. The checks across a cell are made on
 *   both of its node rows, so a cell is interpolated on all of its rows or on none. A cell
 *   with a third difference beyond half its limit is also checked, once per frame, at the
 *   probe's points against the exact model and not interpolated if off by more than
 *   ZC_REMAP_PROBE_TOL_PX there: near a fold every higher term of the inverse grows as
 *   fast as the third, which bounds only a cubic term's error. If no pixel of a cell not
 *   interpolated can sample the source (its ideal points lie outside a box bounding the
 *   undistortion of the source rectangle widened by one pixel, computed at init from 81
 *   evaluations of zc_distortion and a margin for what lies between them: a few px where
 *   the model is one-to-one on the source, about 170 px otherwise), it gets the constant
 *   `outside`; otherwise each of its pixels is computed exactly (zc_distort_point per
 *   pixel, then the same 1/256 px rounding and bilinear sampling, the constant where the
 *   model is not invertible). The step probe counts such per-pixel cells as failing at
 *   all but the smallest step, so a finer grid is preferred where it can interpolate them.
 *   Ordinary lenses and output cameras rarely take that path (measured for the lenses of
 *   tests/lib/test_remap.c and bench/bench_remap.cpp at 640x480 .. 1920x1080 and output
 *   focal lengths 0.15x .. 2x the lens's: none, except 416 and 768 pixels of 307200 for
 *   the benchmark's 640x480 lens at 0.15x and 0.3x); such a pixel costs a Newton solve.
 *   With GCC on x86-64 the 8-bit sampler has an AVX2 copy chosen at run time (the same
 *   output bit for bit).
 *
 * Errors: every function returns ZC_OK or a negative ZC_ERR_*; on error nothing is written
 * (neither the output image nor the plan, except as stated).
 */
#ifndef ZOOMCAL_REMAP_H
#define ZOOMCAL_REMAP_H

#include <stddef.h>
#include <stdint.h>
#include "zoomcal/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Pixel formats: one unsigned grey sample per pixel, native byte order. */
#define ZC_PIXEL_U8 1  /* uint8_t, 0..255 */
#define ZC_PIXEL_U16 2 /* uint16_t, 0..65535; pixel rows 2-byte aligned */

/* Largest image side (source or full output image) in pixels. */
#define ZC_REMAP_MAX_DIM 8192
/* Grid steps tried by zc_remap_init, output pixels, powers of two. */
#define ZC_REMAP_MAX_STEP 64
#define ZC_REMAP_MIN_STEP 8
/* Position error allowed at the probe points, pixels. Between them it grows a little:
   over every pixel of 800 random output cameras, regions and lenses accepted with this
   tolerance the worst was 0.0171 px (1.27 x), within the 0.02 px budget. */
#define ZC_REMAP_PROBE_TOL_PX 0.0135

/* What to produce. All sizes in pixels; rows and columns in stored-image indices. */
typedef struct zc_remap_config {
    zc_intrinsics src_cam;        /* camera that took the observed image (full model) */
    zc_intrinsics dst_cam;        /* ideal output camera: x0, y0, fx, fy used, distortion
                                     and r0 ignored; pass src_cam for "same camera" */
    size_t src_width, src_height; /* observed image, 1..ZC_REMAP_MAX_DIM */
    size_t dst_width, dst_height; /* full output image, 1..ZC_REMAP_MAX_DIM: defines the
                                     output o-xy (row j is y = dst_height - 1 - j) */
    size_t roi_col, roi_row;      /* region of interest produced: top-left column and row */
    size_t roi_width, roi_height; /* >= 1, inside the full output image */
    int format;                   /* ZC_PIXEL_U8 or ZC_PIXEL_U16, source and output alike */
    uint32_t outside;             /* value of source pixels outside the image (<= 255 for
                                     U8, <= 65535 for U16) */
} zc_remap_config;

/*
 * A remapping plan: filled by zc_remap_init, used by zc_remap_rows. Caller-owned; treat the
 * fields as private. It points into the caller's working memory, which must outlive it.
 */
typedef struct zc_remap {
    zc_remap_config cfg;
    zc_real scale_x, scale_y; /* src.f / dst.f */
    zc_real reach[4];         /* ideal box that can sample the source: x min, max, y min, max */
    uint32_t *slot[4];        /* node rows in working memory, interleaved (col, row) */
    void *taps;               /* the sampler's scratch in working memory */
    int64_t *terms;           /* per node column: curvature terms of the cell row */
    unsigned char *column;    /* per node column: flags of the cell row */
    size_t terms_row;         /* cell row they hold, or SIZE_MAX */
    const uint32_t *rows[4];  /* its node rows k-1 .. k+2 (slots), NULL where absent */
    size_t slot_row[4];       /* node row held by each slot, or SIZE_MAX */
    size_t nodes;             /* grid nodes per row */
    size_t node_rows;         /* rows of grid nodes */
    unsigned step, shift;     /* grid step = 1 << shift, output pixels */
    uint32_t ready;           /* ZC_REMAP_READY once initialised */
} zc_remap;

#define ZC_REMAP_READY 0x7a637270u

/*
 * Bytes of working memory zc_remap_init needs for an output region roi_width pixels wide:
 * room for the plan while it is built and the sampler's scratch, then per grid node of a
 * row at the smallest step four node rows and the cell row's curvature terms and flags,
 * 49 * ((roi_width - 1) / ZC_REMAP_MIN_STEP + 2) bytes and about 650 more (12.2 KB at
 * 1920 on a 64-bit host).
 * Returns 0 when roi_width is 0 or above ZC_REMAP_MAX_DIM.
 */
size_t zc_remap_work_size(size_t roi_width);

/*
 * Validate cfg, choose the grid step (see Method above) and set up `plan` over `work`
 * (at least zc_remap_work_size(cfg->roi_width) bytes, 8-byte aligned, owned by the caller
 * for the plan's lifetime; it is overwritten, also on error). Evaluates the distortion at
 * a few hundred points per step tried; the other grid nodes are computed by
 * zc_remap_rows as it goes.
 * Errors:
 *   ZC_ERR_INVAL    NULL pointer; invalid src_cam (zc_intrinsics_check); dst_cam x0, y0, fx,
 *                   fy not finite or fx, fy <= 0; a size 0 or > ZC_REMAP_MAX_DIM; the region
 *                   not inside the output image; unknown format; `outside` out of range;
 *                   work not 8-byte aligned.
 *   ZC_ERR_NOSPACE  work_size < zc_remap_work_size(cfg->roi_width).
 *   ZC_ERR_NOCONV   even at ZC_REMAP_MIN_STEP the interpolation error exceeds
 *                   ZC_REMAP_PROBE_TOL_PX (distortion too strongly curved for the grid).
 * On error *plan is not written.
 */
int zc_remap_init(zc_remap *plan, const zc_remap_config *cfg, void *work, size_t work_size);

/*
 * Produce rows first_row .. first_row + n_rows - 1 of the region of interest (0 = its top
 * row) into dst: pixel (column c, band row k) of the band at
 * dst + k * dst_stride + c * bytes_per_pixel, c = 0 .. roi_width - 1. Bands may come in
 * any order; consecutive bands reuse the grid nodes already computed (each node row is
 * then computed once per frame).
 *   src, src_size, src_stride: the whole observed image, src_width x src_height, top row
 *       first, rows src_stride bytes apart; src_size bytes readable.
 *   dst, dst_size, dst_stride: the band's output, dst_size bytes writable.
 * Errors:
 *   ZC_ERR_INVAL    NULL plan/src/dst or plan not initialised; the band not inside the
 *                   region (n_rows == 0 included); a stride smaller than a row; for U16 a
 *                   pointer or stride not 2-byte aligned.
 *   ZC_ERR_NOSPACE  src_size < src_stride * (src_height - 1) + row bytes, or dst_size <
 *                   dst_stride * (n_rows - 1) + row bytes.
 * On error nothing is written to dst.
 */
int zc_remap_rows(zc_remap *plan, const void *src, size_t src_size, size_t src_stride,
                  size_t first_row, size_t n_rows, void *dst, size_t dst_size,
                  size_t dst_stride);

/*
 * The source positions the sampler uses for row `row` of the region of interest, exactly
 * as zc_remap_rows uses them (grid interpolation and 1/256 px rounding included), in the
 * source's o-xy (pixels, y up): xy[2c], xy[2c + 1] for column c = 0 .. roi_width - 1.
 * Pixels without a source position (their cell not interpolated, see Method, and the
 * model not invertible there or the position beyond 16000 px; or their interpolated cell
 * beyond the coordinate range) get x = y = -2 * ZC_REMAP_MAX_DIM, outside every source
 * image. For verification and for callers that sample themselves.
 * Errors: ZC_ERR_INVAL for NULL, an uninitialised plan or row >= roi_height;
 * ZC_ERR_NOSPACE when n_xy < 2 * roi_width. Nothing written on error.
 */
int zc_remap_source_coords(zc_remap *plan, size_t row, zc_real *xy, size_t n_xy);

#ifdef __cplusplus
}
#endif

#endif /* ZOOMCAL_REMAP_H */
