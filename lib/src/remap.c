/*
 * Image undistortion over a coarse grid of exact model evaluations. See zoomcal/remap.h.
 *
 * Fixed point: a source position (column, row) is held as an unsigned 32-bit value
 *   v = (c + ZC_BIAS) * 2^16 + 128,   |c| < ZC_COORD_LIMIT,
 * so every value is positive (no shifts of negative numbers), and truncating v to 1/256 px
 * (v >> 8) rounds c to the nearest 1/256 px: the sampler's column is v >> 16 - ZC_BIAS and
 * its weight (v >> 8) & 255. Between grid nodes positions are interpolated exactly in
 * 64-bit integers (the grid step is a power of two).
 */
#include <stdint.h>
#include "zoomcal/remap.h"
#include "zc_math.h"

#define ZC_BIAS 16384                       /* pixels added before conversion */
#define ZC_COORD_LIMIT 16000                /* |position| beyond this: node invalid */
#define ZC_NODE_INVALID UINT32_C(0xffffffff)
#define ZC_PROBES_PER_LINE 16               /* probe cells along each border and diagonal */
#define ZC_CELL_UNKNOWN ZC_C(1e30)          /* cell_error: interior point not invertible */

static size_t bytes_per_pixel(int format)
{
    return format == ZC_PIXEL_U16 ? 2 : 1;
}

/* Grid cells needed to cover n output pixels (nodes at 0, s, 2s, ... reaching >= n-1). */
static size_t cells_for(size_t n, unsigned shift)
{
    size_t s = (size_t)1 << shift;
    size_t c = (n - 1 + s - 1) >> shift;
    return c == 0 ? 1 : c;
}

size_t zc_remap_work_size(size_t roi_width)
{
    if (roi_width == 0 || roi_width > ZC_REMAP_MAX_DIM)
        return 0;
    /* two node rows, (cells + 1) nodes of two uint32 each, at the smallest step */
    return 2 * ((roi_width - 1) / ZC_REMAP_MIN_STEP + 2) * 2 * sizeof(uint32_t);
}

/* Ideal source pixel (o-xy) viewing the same ray as output position (oc, orow). */
static void ideal_source(const zc_remap *p, zc_real oc, zc_real orow, zc_real *xu, zc_real *yu)
{
    const zc_intrinsics *s = &p->cfg.src_cam, *d = &p->cfg.dst_cam;
    const zc_real v = (zc_real)(p->cfg.dst_height - 1) - orow;
    *xu = s->x0 + p->scale_x * (oc - d->x0);
    *yu = s->y0 + p->scale_y * (v - d->y0);
}

/*
 * Exact source position (column, row in stored-image indices) of output position
 * (oc, orow) (stored-image indices of the full output image, fractional allowed).
 */
static int exact_source(const zc_remap *p, zc_real oc, zc_real orow, zc_real *col, zc_real *row)
{
    zc_real xu, yu, x, y;
    int st;
    ideal_source(p, oc, orow, &xu, &yu);
    st = zc_distort_point(&p->cfg.src_cam, xu, yu, &x, &y);
    if (st != ZC_OK)
        return st;
    *col = x;
    *row = (zc_real)(p->cfg.src_height - 1) - y;
    return ZC_OK;
}

/*
 * The observed pixel of ideal pixel (xu, yu), like zc_distort_point, but Newton on
 * x - d(x) = xu is started at *x, *y: the previous grid node's solution moved by the ideal
 * step, which along a row of nodes is within a pixel, so two or three steps (each one
 * zc_distortion call) reach the tolerance where zc_distort_point's generic start needs
 * more. Converged when the residual is below 1e-5 px (plus float rounding of the
 * coordinates) with the mapping's Jacobian positive; otherwise zc_distort_point decides
 * (and reports a fold). Returns its status.
 */
static int observed_warm(const zc_intrinsics *in, zc_real xu, zc_real yu, zc_real *x, zc_real *y)
{
    const zc_real tol = ZC_C(1e-5) + 4 * ZC_EPS * (ZC_FABS(xu) + ZC_FABS(yu));
    zc_real px = *x, py = *y;
    int it;
    for (it = 0; it < 6; it++) {
        zc_real d[2], J[4], a, b, c, e, det, rx, ry;
        if (zc_distortion(in, px, py, d, J) != ZC_OK)
            break;
        rx = px - d[0] - xu;
        ry = py - d[1] - yu;
        a = 1 - J[0];
        b = -J[1];
        c = -J[2];
        e = 1 - J[3];
        det = a * e - b * c;
        if (!(det > 0))
            break;
        if (ZC_FABS(rx) <= tol && ZC_FABS(ry) <= tol) {
            *x = px;
            *y = py;
            return ZC_OK;
        }
        px -= (e * rx - b * ry) / det;
        py -= (a * ry - c * rx) / det;
    }
    return zc_distort_point(in, xu, yu, x, y);
}

/* 16.16 biased fixed point of a position component; 0 if out of range. */
static uint32_t fixed_of(zc_real c)
{
    int32_t f;
    if (!(c > -ZC_COORD_LIMIT && c < ZC_COORD_LIMIT))
        return 0;
    f = (int32_t)ZC_FLOOR(c * 65536 + ZC_C(0.5));
    return (uint32_t)(f + (int32_t)ZC_BIAS * 65536 + 128);
}

/*
 * Grid node row k (of the region of interest) into node[0 .. 2*nodes-1]. The ideal
 * positions of a node row are evenly spaced, so each node's Newton start is the linear
 * extrapolation of the two before it (off by about step^2 |d''|, a few thousandths of a
 * pixel), which converges in one step.
 */
static void node_row(const zc_remap *p, size_t k, uint32_t *node)
{
    const zc_real orow = (zc_real)(p->cfg.roi_row + (k << p->shift));
    const zc_real top = (zc_real)(p->cfg.src_height - 1);
    zc_real x1 = 0, y1 = 0, x2 = 0, y2 = 0; /* the previous two solutions */
    int have = 0;                           /* how many of them are valid and adjacent */
    size_t n;
    for (n = 0; n < p->nodes; n++) {
        zc_real xu, yu, x, y;
        uint32_t fc = 0, fr = 0;
        ideal_source(p, (zc_real)(p->cfg.roi_col + (n << p->shift)), orow, &xu, &yu);
        if (have == 2) {
            x = 2 * x1 - x2;
            y = 2 * y1 - y2;
        } else if (have == 1) {
            /* one neighbour: move it by the ideal step */
            zc_real pxu, pyu;
            ideal_source(p, (zc_real)(p->cfg.roi_col + ((n - 1) << p->shift)), orow, &pxu, &pyu);
            x = x1 + (xu - pxu);
            y = y1 + (yu - pyu);
        } else {
            x = xu;
            y = yu;
        }
        if (observed_warm(&p->cfg.src_cam, xu, yu, &x, &y) == ZC_OK) {
            fc = fixed_of(x);
            fr = fixed_of(top - y);
            x2 = x1;
            y2 = y1;
            x1 = x;
            y1 = y;
            have = have < 2 ? have + 1 : 2;
        } else {
            have = 0;
        }
        node[2 * n] = (fc != 0 && fr != 0) ? fc : ZC_NODE_INVALID;
        node[2 * n + 1] = (fc != 0 && fr != 0) ? fr : ZC_NODE_INVALID;
    }
}

/* Make node_a / node_b hold the nodes above and below cell row k. */
static void load_cell_row(zc_remap *p, size_t k)
{
    if (p->loaded == k)
        return;
    if (p->loaded != SIZE_MAX && p->loaded + 1 == k) {
        uint32_t *t = p->node_a;
        p->node_a = p->node_b;
        p->node_b = t;
    } else {
        node_row(p, k, p->node_a);
    }
    node_row(p, k + 1, p->node_b);
    p->loaded = k;
}

/* ------------------------------------------------------------------ step choice */

typedef struct probe_point {
    zc_real col, row;
} probe_point;

/*
 * Interpolation error of grid cell (n, k) at step 1 << shift: the largest distance between
 * the exact position and the bilinear one at the cell centre and at the midpoints of its
 * top and left edges (where a bilinear cell's error peaks). Returns a negative value when
 * the model cannot be evaluated at a corner (the cell is then filled with the constant,
 * its accuracy does not matter), and ZC_CELL_UNKNOWN when only an interior point fails
 * (the cell straddles a fold of the lens: a finer grid is tried first).
 */
static zc_real cell_error(const zc_remap *p, unsigned shift, size_t n, size_t k)
{
    const zc_real s = (zc_real)((size_t)1 << shift);
    const zc_real c0 = (zc_real)p->cfg.roi_col + (zc_real)n * s;
    const zc_real r0 = (zc_real)p->cfg.roi_row + (zc_real)k * s;
    static const zc_real at[7][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1},
                                     {ZC_C(0.5), ZC_C(0.5)}, {ZC_C(0.5), 0}, {0, ZC_C(0.5)}};
    probe_point q[7];
    zc_real worst = 0;
    int i;
    for (i = 0; i < 7; i++)
        if (exact_source(p, c0 + at[i][0] * s, r0 + at[i][1] * s, &q[i].col, &q[i].row) != ZC_OK)
            return i < 4 ? -1 : ZC_CELL_UNKNOWN;
    for (i = 4; i < 7; i++) {
        /* bilinear weights of the probe point from its offsets in the cell */
        const zc_real u = at[i][0], v = at[i][1];
        const zc_real w00 = (1 - u) * (1 - v), w10 = u * (1 - v), w01 = (1 - u) * v, w11 = u * v;
        const zc_real ec = w00 * q[0].col + w10 * q[1].col + w01 * q[2].col + w11 * q[3].col -
                           q[i].col;
        const zc_real er = w00 * q[0].row + w10 * q[1].row + w01 * q[2].row + w11 * q[3].row -
                           q[i].row;
        const zc_real e = ZC_SQRT(ec * ec + er * er);
        if (e > worst)
            worst = e;
    }
    return worst;
}

/*
 * Does the step 1 << shift keep the probed interpolation error within tolerance? Cells
 * straddling a fold count as failing unless `last` (the smallest step: accepted there, as
 * the fold lies outside the lens's image circle and so, in practice, outside the source).
 */
static int step_is_fine(const zc_remap *p, unsigned shift, int last)
{
    const size_t cx = cells_for(p->cfg.roi_width, shift), cy = cells_for(p->cfg.roi_height, shift);
    const size_t line = ZC_PROBES_PER_LINE;
    size_t i;
    for (i = 0; i <= line; i++) {
        /* i-th of line+1 evenly spread cells along the edges and the two diagonals */
        const size_t n = (cx - 1) * i / line, k = (cy - 1) * i / line;
        const size_t cells[6][2] = {{n, 0}, {n, cy - 1}, {0, k}, {cx - 1, k}, {n, k},
                                    {n, cy - 1 - k}};
        int j;
        for (j = 0; j < 6; j++) {
            const zc_real e = cell_error(p, shift, cells[j][0], cells[j][1]);
            if (e > (zc_real)ZC_REMAP_PROBE_TOL_PX && !(last && e == ZC_CELL_UNKNOWN))
                return 0;
        }
    }
    return 1;
}

static unsigned log2_of(unsigned v)
{
    unsigned s = 0;
    while ((1u << (s + 1)) <= v)
        s++;
    return s;
}

/* ------------------------------------------------------------------ init */

static int dst_camera_ok(const zc_intrinsics *d)
{
    return ZC_FINITE(d->x0) && ZC_FINITE(d->y0) && ZC_FINITE(d->fx) && ZC_FINITE(d->fy) &&
           d->fx > 0 && d->fy > 0;
}

static int dim_ok(size_t v)
{
    return v >= 1 && v <= ZC_REMAP_MAX_DIM;
}

static int config_ok(const zc_remap_config *c)
{
    if (zc_intrinsics_check(&c->src_cam) != ZC_OK || !dst_camera_ok(&c->dst_cam))
        return 0;
    if (!dim_ok(c->src_width) || !dim_ok(c->src_height) || !dim_ok(c->dst_width) ||
        !dim_ok(c->dst_height) || !dim_ok(c->roi_width) || !dim_ok(c->roi_height))
        return 0;
    if (c->roi_col > c->dst_width - c->roi_width || c->roi_row > c->dst_height - c->roi_height)
        return 0;
    if (c->format == ZC_PIXEL_U8)
        return c->outside <= 255;
    if (c->format == ZC_PIXEL_U16)
        return c->outside <= 65535;
    return 0;
}

int zc_remap_init(zc_remap *plan, const zc_remap_config *cfg, void *work, size_t work_size)
{
    zc_remap p;
    unsigned shift;
    if (plan == NULL || cfg == NULL || work == NULL || !config_ok(cfg))
        return ZC_ERR_INVAL;
    if (((uintptr_t)work & 3) != 0)
        return ZC_ERR_INVAL;
    if (work_size < zc_remap_work_size(cfg->roi_width))
        return ZC_ERR_NOSPACE;
    p.cfg = *cfg;
    p.scale_x = cfg->src_cam.fx / cfg->dst_cam.fx;
    p.scale_y = cfg->src_cam.fy / cfg->dst_cam.fy;
    if (!ZC_FINITE(p.scale_x) || !ZC_FINITE(p.scale_y) || !(p.scale_x > 0) || !(p.scale_y > 0))
        return ZC_ERR_INVAL;
    for (shift = log2_of(ZC_REMAP_MAX_STEP);; shift--) {
        const int last = shift == log2_of(ZC_REMAP_MIN_STEP);
        if (step_is_fine(&p, shift, last))
            break;
        if (last)
            return ZC_ERR_NOCONV;
    }
    p.shift = shift;
    p.step = 1u << shift;
    p.nodes = cells_for(cfg->roi_width, shift) + 1;
    p.node_a = (uint32_t *)work;
    p.node_b = p.node_a + 2 * p.nodes;
    p.loaded = SIZE_MAX;
    p.ready = ZC_REMAP_READY;
    *plan = p;
    return ZC_OK;
}

/* ------------------------------------------------------------------ rows */

/*
 * One run of output pixels along a row within one grid cell. Pixel i of the run is at
 * (x0 + i dx, y0 + i dy) (biased fixed point, modulo 2^32): dx, dy are the cell's
 * node-to-node differences divided by the step and rounded to 2^-16 px, so the position
 * drifts from exact linear interpolation by at most step / 2 * 2^-16 < 0.0005 px.
 * (xl, yl) is the run's last position. valid == 0: the cell has an invalid node.
 */
typedef struct zc_run {
    size_t col, count;
    uint32_t x0, y0, xl, yl;
    int32_t dx, dy;
    int valid;
} zc_run;

typedef void (*run_fn)(const zc_remap *p, const zc_run *run, void *ctx);

/* Node value of row position t (0 .. step-1) between cell-row nodes a and b. */
static uint32_t lerp_node(uint32_t a, uint32_t b, uint32_t t, unsigned shift)
{
    const uint64_t s = (uint64_t)1 << shift;
    return (uint32_t)(((uint64_t)a * (s - t) + (uint64_t)b * t) >> shift);
}

/* (b - a) / 2^shift rounded to nearest, without shifting negative numbers. */
static int32_t per_pixel(uint32_t a, uint32_t b, unsigned shift)
{
    const uint32_t half = (1u << shift) >> 1;
    return b >= a ? (int32_t)((b - a + half) >> shift) : -(int32_t)((a - b + half) >> shift);
}

/* Split row `row` of the region into runs, one per grid cell, and hand them to fn. */
static void walk_row(zc_remap *p, size_t row, run_fn fn, void *ctx)
{
    const size_t k = row >> p->shift;
    const uint32_t t = (uint32_t)(row - (k << p->shift));
    size_t n;
    zc_run run;
    uint32_t px = 0, py = 0;
    int prev_valid = 0;
    load_cell_row(p, k);
    for (n = 0; n < p->nodes; n++) {
        const uint32_t *a = p->node_a + 2 * n, *b = p->node_b + 2 * n;
        const int valid = a[0] != ZC_NODE_INVALID && b[0] != ZC_NODE_INVALID;
        const uint32_t x = valid ? lerp_node(a[0], b[0], t, p->shift) : 0;
        const uint32_t y = valid ? lerp_node(a[1], b[1], t, p->shift) : 0;
        const size_t c0 = n > 0 ? (n - 1) << p->shift : 0;
        if (n > 0 && c0 < p->cfg.roi_width) {
            const size_t c1 = c0 + p->step;
            run.col = c0;
            run.count = (c1 < p->cfg.roi_width ? c1 : p->cfg.roi_width) - c0;
            run.valid = prev_valid && valid;
            run.x0 = px;
            run.y0 = py;
            run.dx = run.valid ? per_pixel(px, x, p->shift) : 0;
            run.dy = run.valid ? per_pixel(py, y, p->shift) : 0;
            run.xl = px + (uint32_t)run.dx * (uint32_t)(run.count - 1);
            run.yl = py + (uint32_t)run.dy * (uint32_t)(run.count - 1);
            fn(p, &run, ctx);
        }
        px = x;
        py = y;
        prev_valid = valid;
    }
}

/* Source pixel index of a position's fixed-point value (may be negative). */
static long pixel_index(uint32_t v)
{
    return (long)(v >> 16) - ZC_BIAS;
}

/*
 * Whole run inside [0, W-2] x [0, H-2], so every 2 x 2 neighbourhood is in the image
 * (positions along a run are monotone, so its ends bound it).
 */
static int run_inside(const zc_remap *p, const zc_run *r)
{
    const long w = (long)p->cfg.src_width - 1, h = (long)p->cfg.src_height - 1;
    const long x0 = pixel_index(r->x0), x1 = pixel_index(r->xl);
    const long y0 = pixel_index(r->y0), y1 = pixel_index(r->yl);
    return x0 >= 0 && x0 < w && x1 >= 0 && x1 < w && y0 >= 0 && y0 < h && y1 >= 0 && y1 < h;
}

typedef struct sample_ctx {
    const unsigned char *src;
    size_t src_stride;
    unsigned char *dst; /* first pixel of the output row */
} sample_ctx;

/*
 * Bilinear sampling of one run, for one pixel type T with accumulator ACC. Weights are
 * 8-bit (1/256 px): top = (p00 << 8) + (p01 - p00) fx, in [0, max << 8];
 * out = ((top << 8) + (bot - top) fy + 2^15) >> 16, up to 65535 * 2^16 for 16-bit pixels
 * (hence a 64-bit ACC there; 32 bits suffice for 8-bit). Inside the image the bias is
 * removed once per run, so the fast loop indexes with plain shifts.
 */
#define ZC_DEFINE_SAMPLER(NAME, T, ACC, FAST)                                                   \
    static uint32_t NAME##_tap(const zc_remap *p, const sample_ctx *c, long x, long y)     \
    {                                                                                      \
        if (x < 0 || y < 0 || x >= (long)p->cfg.src_width || y >= (long)p->cfg.src_height) \
            return p->cfg.outside;                                                         \
        return ((const T *)(c->src + (size_t)y * c->src_stride))[x];                       \
    }                                                                                      \
    static T NAME##_blend(int32_t p00, int32_t p01, int32_t p10, int32_t p11, int32_t fx,  \
                          int32_t fy)                                                      \
    {                                                                                      \
        const int32_t top = (p00 << 8) + (p01 - p00) * fx;                                 \
        const int32_t bot = (p10 << 8) + (p11 - p10) * fx;                                 \
        return (T)((((ACC)top << 8) + (ACC)(bot - top) * fy + 32768) >> 16);               \
    }                                                                                      \
    static void NAME(const zc_remap *p, const zc_run *r, void *vctx)                       \
    {                                                                                      \
        const sample_ctx *c = (const sample_ctx *)vctx;                                    \
        T *out = (T *)c->dst + r->col;                                                     \
        const uint32_t dx = (uint32_t)r->dx, dy = (uint32_t)r->dy;                         \
        const size_t count = r->count; /* locals: out may alias nothing, but say so */      \
        uint32_t xv = r->x0, yv = r->y0;                                                   \
        size_t i;                                                                          \
        if (!r->valid) {                                                                   \
            for (i = 0; i < r->count; i++)                                                 \
                out[i] = (T)p->cfg.outside;                                                \
        } else if (run_inside(p, r)) {                                                     \
            const unsigned char *src = c->src;                                             \
            const size_t stride = c->src_stride;                                           \
            xv -= (uint32_t)ZC_BIAS << 16;                                                 \
            yv -= (uint32_t)ZC_BIAS << 16;                                                 \
            for (i = 0; i < count; i++, xv += dx, yv += dy) {                              \
                const T *r0 = (const T *)(src + (yv >> 16) * stride) + (xv >> 16);         \
                const T *r1 = (const T *)((const unsigned char *)r0 + stride);             \
                out[i] = FAST(r0, r1, (xv >> 8) & 255, (yv >> 8) & 255);                   \
            }                                                                              \
        } else {                                                                           \
            for (i = 0; i < r->count; i++, xv += dx, yv += dy) {                           \
                const long ix = pixel_index(xv), iy = pixel_index(yv);                     \
                out[i] = NAME##_blend(                                                     \
                    (int32_t)NAME##_tap(p, c, ix, iy), (int32_t)NAME##_tap(p, c, ix + 1, iy), \
                    (int32_t)NAME##_tap(p, c, ix, iy + 1),                                 \
                    (int32_t)NAME##_tap(p, c, ix + 1, iy + 1), (int32_t)((xv >> 8) & 255), \
                    (int32_t)((yv >> 8) & 255));                                           \
            }                                                                              \
        }                                                                                  \
    }

/*
 * Fast 8-bit blend: both rows in one 32-bit multiply pair, top in the low and bottom in
 * the high 16 bits (each p (256 - fx) + q fx <= 255 * 256 < 2^16, so no carry crosses).
 */
static uint8_t blend_u8_pair(const uint8_t *r0, const uint8_t *r1, uint32_t fx, uint32_t fy)
{
    const uint32_t left = r0[0] | ((uint32_t)r1[0] << 16), right = r0[1] | ((uint32_t)r1[1] << 16);
    const uint32_t rows = left * (256 - fx) + right * fx;
    return (uint8_t)(((rows & 0xffff) * (256 - fy) + (rows >> 16) * fy + 32768) >> 16);
}

#define ZC_BLEND_U16(r0, r1, fx, fy) \
    sample_run_u16_blend(r0[0], r0[1], r1[0], r1[1], (int32_t)(fx), (int32_t)(fy))

ZC_DEFINE_SAMPLER(sample_run_u8, uint8_t, int32_t, blend_u8_pair)
ZC_DEFINE_SAMPLER(sample_run_u16, uint16_t, int64_t, ZC_BLEND_U16)

/* Bytes needed to hold `rows` rows of `row_bytes` with the given stride; 0 on overflow. */
static size_t span_bytes(size_t rows, size_t stride, size_t row_bytes)
{
    if (rows - 1 > 0 && stride > ((size_t)-1 - row_bytes) / (rows - 1))
        return 0;
    return (rows - 1) * stride + row_bytes;
}

static int plan_ok(const zc_remap *p)
{
    return p != NULL && p->ready == ZC_REMAP_READY;
}

int zc_remap_rows(zc_remap *plan, const void *src, size_t src_size, size_t src_stride,
                  size_t first_row, size_t n_rows, void *dst, size_t dst_size,
                  size_t dst_stride)
{
    size_t bpp, src_row, dst_row, need, r;
    sample_ctx ctx;
    if (!plan_ok(plan) || src == NULL || dst == NULL)
        return ZC_ERR_INVAL;
    bpp = bytes_per_pixel(plan->cfg.format);
    if (n_rows == 0 || first_row >= plan->cfg.roi_height ||
        n_rows > plan->cfg.roi_height - first_row)
        return ZC_ERR_INVAL;
    src_row = plan->cfg.src_width * bpp;
    dst_row = plan->cfg.roi_width * bpp;
    if (src_stride < src_row || dst_stride < dst_row)
        return ZC_ERR_INVAL;
    if (bpp == 2 && ((((uintptr_t)src | (uintptr_t)dst) & 1) != 0 ||
                     ((src_stride | dst_stride) & 1) != 0))
        return ZC_ERR_INVAL;
    need = span_bytes(plan->cfg.src_height, src_stride, src_row);
    if (need == 0 || src_size < need)
        return ZC_ERR_NOSPACE;
    need = span_bytes(n_rows, dst_stride, dst_row);
    if (need == 0 || dst_size < need)
        return ZC_ERR_NOSPACE;
    ctx.src = (const unsigned char *)src;
    ctx.src_stride = src_stride;
    for (r = 0; r < n_rows; r++) {
        ctx.dst = (unsigned char *)dst + r * dst_stride;
        walk_row(plan, first_row + r, bpp == 2 ? sample_run_u16 : sample_run_u8, &ctx);
    }
    return ZC_OK;
}

/* ------------------------------------------------------------------ coordinates */

typedef struct coords_ctx {
    zc_real *xy;
} coords_ctx;

/* The position the sampler uses, (v >> 8) / 256 - bias, in o-xy. */
static void coords_run(const zc_remap *p, const zc_run *r, void *vctx)
{
    const coords_ctx *c = (const coords_ctx *)vctx;
    const zc_real top = (zc_real)(p->cfg.src_height - 1);
    uint32_t xv = r->x0, yv = r->y0;
    size_t i;
    for (i = 0; i < r->count; i++, xv += (uint32_t)r->dx, yv += (uint32_t)r->dy) {
        zc_real *o = c->xy + 2 * (r->col + i);
        if (!r->valid) {
            o[0] = o[1] = -2 * (zc_real)ZC_REMAP_MAX_DIM;
        } else {
            o[0] = (zc_real)(xv >> 8) / 256 - ZC_BIAS;
            o[1] = top - ((zc_real)(yv >> 8) / 256 - ZC_BIAS);
        }
    }
}

int zc_remap_source_coords(zc_remap *plan, size_t row, zc_real *xy, size_t n_xy)
{
    coords_ctx ctx;
    if (!plan_ok(plan) || xy == NULL || row >= plan->cfg.roi_height)
        return ZC_ERR_INVAL;
    if (n_xy / 2 < plan->cfg.roi_width)
        return ZC_ERR_NOSPACE;
    ctx.xy = xy;
    walk_row(plan, row, coords_run, &ctx);
    return ZC_OK;
}
