/*
 * Image undistortion over a coarse grid of exact model evaluations. See zoomcal/remap.h.
 *
 * Fixed point: a source position (column, row) is held as an unsigned 32-bit value
 *   v = (c + ZC_BIAS) * 2^16 + 128,   |c| < ZC_COORD_LIMIT,
 * so every value is positive (no shifts of negative numbers), and truncating v to 1/256 px
 * (v >> 8) rounds c to the nearest 1/256 px: the sampler's column is v >> 16 - ZC_BIAS and
 * its weight (v >> 8) & 255. Along a run positions are stepped in 64-bit units of
 * 2^-32 px (v << 16) by exact forward differences (the step is a power of two).
 */
#include <stdint.h>
#include "zoomcal/remap.h"
#include "zc_math.h"

/*
 * With GCC on x86-64 the 8-bit sampler has a second copy for AVX2 (positions stepped 8
 * lanes at a time, the pixel pairs picked by pshufb from 16-byte source rows or read by
 * hardware gathers: inside_u8_avx2), chosen at run time (ZC_DISPATCH); it gives the same
 * output bit for bit (integer arithmetic throughout).
 * ZC_NO_DISPATCH leaves the portable C alone, as on every other target.
 */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(ZC_NO_DISPATCH)
#define ZC_DISPATCH 1
#include <immintrin.h>
#endif
/* On 32-bit ARM (the Cortex-M4F has no SIMD) the 8-bit sampler's chunked loops gain
   nothing and cost code: one plain loop serves both formats (inside_any). */
#if defined(__arm__) || defined(__thumb__)
#define ZC_ONE_SAMPLER 1
#endif

#define ZC_BIAS 16384                       /* pixels added before conversion */
#define ZC_COORD_LIMIT 16000                /* |position| beyond this: node invalid */
#define ZC_NODE_INVALID UINT32_C(0xffffffff)
#define ZC_SLOTS 4                          /* node rows held: k-1 .. k+2 of cell row k */
#define ZC_PROBE_ROWS 5                     /* cell rows probed per step tried */
#define ZC_PROBE_CELLS 8                    /* cells probed per row, spread, ends included */
#define ZC_MIN_CELLS 4                      /* cells across and down above the smallest step */
#define ZC_STEEP_PX 8                       /* source px per output px beyond which a cell
                                               is not interpolated (exact per pixel) */
/* The curvature-corrected interpolation leaves, for a cubic term, at most |third
   difference| * max u (1 - u) (1/2 - u) / 6 = |d3| / 124.7 between two nodes. A cell
   whose third difference down or across says more than 0.0085 px is rendered exactly
   (both: 0.017 px, with the 1/256 px rounding within the 0.02 px budget). 2^-16 px. */
#define ZC_D3_LIMIT ((int64_t)(0.0085 * 124 * 65536))
#define ZC_REACH_SAMPLES 9                  /* per side, grid of undistort for the reach */
#define ZC_COL_VALID 1                      /* column flags, see column_terms */
#define ZC_COL_FINE 2
#define ZC_COL_RISKY 4                      /* a third difference down it beyond half its limit */
#define ZC_COL_EXACT 8                      /* cell n (columns n, n + 1) not interpolated */
#define ZC_COL_RISKY_ACROSS 16              /* cell n: a third difference across beyond half */

/* Keeps a big frame off the other call paths of its caller (stack bound of remap.h). */
#if defined(__GNUC__)
#define ZC_NOINLINE __attribute__((noinline))
#define ZC_ALWAYS_INLINE __inline__ __attribute__((always_inline))
#else
#define ZC_NOINLINE
#define ZC_ALWAYS_INLINE
#endif
/* The per-run set-up inlined where code size and stack are not the constraint (-6 % of a
   640x480 frame on x86-64); on 32-bit ARM a frame of its own. */
#ifdef ZC_ONE_SAMPLER
#define ZC_RUN_INLINE
#else
#define ZC_RUN_INLINE ZC_ALWAYS_INLINE
#endif

static size_t bytes_per_pixel(int format)
{
    return format == ZC_PIXEL_U16 ? 2 : 1;
}

/* Grid cells needed to cover n output pixels: cell c holds pixels c s .. c s + s - 1, so
   ceil(n / s) of them (nodes at 0, s, .., reaching >= n; at most (n - 1) / s + 2 nodes). */
static size_t cells_for(size_t n, unsigned shift)
{
    return (n + ((size_t)1 << shift) - 1) >> shift;
}

/* Scratch of the 8-bit sampler (inside_u8) for ZC_CHUNK pixels: the pixel pairs of the
   upper and lower row (16-bit: left | right << 8) and the weights. */
#define ZC_CHUNK 32
typedef struct zc_taps {
    uint16_t top[ZC_CHUNK], bot[ZC_CHUNK];
    uint8_t fx[ZC_CHUNK], fy[ZC_CHUNK];
} zc_taps;

/* Working memory: the plan (while zc_remap_init builds it), the tap scratch, then per node
   column (at most max_nodes) its two curvature terms, ZC_SLOTS node rows and its flags. */
static size_t plan_bytes(void)
{
    return (sizeof(zc_remap) + 7) & ~(size_t)7;
}

static size_t taps_bytes(void)
{
    return (sizeof(zc_taps) + 7) & ~(size_t)7;
}

/* Grid nodes per row at the smallest step (cells_for(roi_width, min) + 1, bounded). */
static size_t max_nodes(size_t roi_width)
{
    return (roi_width - 1) / ZC_REMAP_MIN_STEP + 2;
}

size_t zc_remap_work_size(size_t roi_width)
{
    if (roi_width == 0 || roi_width > ZC_REMAP_MAX_DIM)
        return 0;
    return plan_bytes() + taps_bytes() +
           max_nodes(roi_width) * (2 * sizeof(int64_t) + ZC_SLOTS * 2 * sizeof(uint32_t) + 1);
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
 * Grid node row k (of the region of interest) into node[0 .. 2*nodes-1]: the exact
 * source position of each node (exact_source), invalid where zc_distort_point fails or
 * the position is beyond the coordinate limits.
 */
static void node_row(const zc_remap *p, size_t k, uint32_t *node)
{
    const zc_real orow = (zc_real)(p->cfg.roi_row + (k << p->shift));
    size_t n;
    for (n = 0; n < p->nodes; n++) {
        zc_real col, row;
        uint32_t fc = 0, fr = 0;
        if (exact_source(p, (zc_real)(p->cfg.roi_col + (n << p->shift)), orow, &col, &row) ==
            ZC_OK) {
            fc = fixed_of(col);
            fr = fixed_of(row);
        }
        node[2 * n] = (fc != 0 && fr != 0) ? fc : ZC_NODE_INVALID;
        node[2 * n + 1] = (fc != 0 && fr != 0) ? fr : ZC_NODE_INVALID;
    }
}

/* The slot holding node row r, or NULL. */
static const uint32_t *held_row(const zc_remap *p, size_t r)
{
    int i;
    for (i = 0; i < ZC_SLOTS; i++)
        if (p->slot_row[i] == r)
            return p->slot[i];
    return NULL;
}

static void column_terms(zc_remap *p, size_t k);

/* Make the slots hold node rows k-1 .. k+2 (those that exist) of cell row k, and the
   column terms those of cell row k. Returns whether the terms were computed afresh (then
   its cells are to be checked: check_cells). */
static ZC_NOINLINE int load_cell_row(zc_remap *p, size_t k)
{
    const size_t lo = k > 0 ? k - 1 : 0;
    const size_t hi = k + 2 < p->node_rows ? k + 2 : p->node_rows - 1;
    size_t r;
    for (r = lo; r <= hi; r++) {
        int i;
        if (held_row(p, r) != NULL)
            continue;
        for (i = 0; i < ZC_SLOTS; i++) /* a slot not needed now: exists, 4 rows at most */
            if (p->slot_row[i] == SIZE_MAX || p->slot_row[i] < lo || p->slot_row[i] > hi)
                break;
        node_row(p, r, p->slot[i]);
        p->slot_row[i] = r;
    }
    if (p->terms_row == k)
        return 0;
    column_terms(p, k);
    return 1;
}

/* ------------------------------------------------------------------ runs */

/*
 * Position of pixel i along a run: x(i) = x(0) + i dx + i(i-1)/2 ddx, in 2^-32 px
 * (biased), stepped by forward differences; likewise y.
 */
typedef struct zc_stepper {
    int64_t x, dx, ddx, y, dy, ddy;
} zc_stepper;

static void step_once(zc_stepper *s)
{
    s->x += s->dx;
    s->dx += s->ddx;
    s->y += s->dy;
    s->dy += s->ddy;
}

/*
 * One run of output pixels along a row within one grid cell. valid == 0: the cell is not
 * interpolated (an invalid node, nodes steep apart or with a large third difference, see
 * curvature, positions beyond the coordinate limits);
 * then exact != 0 when one of its pixels may sample the source (rendered per pixel with
 * zc_distort_point), else every pixel is the constant. inside != 0: every 2 x 2
 * neighbourhood sampled lies in the source.
 */
typedef struct zc_run {
    size_t row, col, count; /* region row and first column */
    zc_stepper at;
    unsigned char valid, exact, inside, outside; /* outside: every tap of every pixel outside */
    unsigned char below_top; /* ZC_DISPATCH: inside, and every tap on source row 1 or below */
} zc_run;

typedef void (*run_fn)(const zc_remap *p, const zc_run *run, void *ctx);

/* A node's value on the current output row: one coordinate per call. */
typedef struct zc_vnode {
    uint32_t x, y;
    unsigned char valid; /* a value (usable as a neighbour's curvature term) */
    unsigned char fine;  /* and the grid represents the mapping down the column there */
} zc_vnode;

static int node_valid(const uint32_t *row, size_t n)
{
    return row != NULL && row[2 * n] != ZC_NODE_INVALID;
}

/* Do two node values of one coordinate lie more than ZC_STEEP_PX px per output px apart? */
static int steep(int64_t a, int64_t b, unsigned shift)
{
    return (a > b ? a - b : b - a) > ((int64_t)ZC_STEEP_PX << (16 + shift));
}

/*
 * The curvature term of the interval (a, b), with neighbours am before a and bp after b
 * where they exist, into *s2: the sum of the second differences at both ends, 2x the one
 * there is, 0 without either. Returns whether the grid represents the mapping over the
 * interval: not when it is steep (see steep), nor when its third difference (with both
 * neighbours) is beyond ZC_D3_LIMIT. On an edge, with one neighbour, there is no third
 * difference: there the one second difference must be within 16 ZC_D3_LIMIT, 17 px (a
 * random sweep of extreme output cameras found edge cells curved beyond it 190 levels
 * off; ordinary ones stay far below). *risky (unless NULL) |= whether the third difference
 * (or the edge's second) is beyond half its limit (see check_cells). Inlined: a frame of its own would
 * deepen the remap calls beyond remap.h's stack bound.
 */
static ZC_ALWAYS_INLINE int curvature(int64_t am, int have_am, int64_t a, int64_t b,
                                      int64_t bp, int have_bp, unsigned shift, int64_t *s2,
                                      int *risky)
{
    const int64_t lo = have_am ? am - 2 * a + b : 0, hi = have_bp ? a - 2 * b + bp : 0;
    const int64_t v = have_am && have_bp ? (hi - lo) * 16 : lo + hi;
    *s2 = have_am && have_bp ? lo + hi : 2 * (lo + hi);
    if (risky != NULL)
        *risky |= v > 8 * ZC_D3_LIMIT || -v > 8 * ZC_D3_LIMIT;
    return !steep(a, b, shift) && !(v > 16 * ZC_D3_LIMIT || -v > 16 * ZC_D3_LIMIT);
}

/* curvature() out of line, for column_terms (not on the deep paths, see curvature). */
static ZC_NOINLINE int curvature_of(const uint32_t *am, const uint32_t *a, const uint32_t *b,
                                    const uint32_t *bp, unsigned shift, int64_t *s2, int *risky)
{
    return curvature(am != NULL ? *am : 0, am != NULL, *a, *b, bp != NULL ? *bp : 0, bp != NULL,
                     shift, s2, risky);
}

/* The node rows k-1 .. k+2 around cell row k (loaded), NULL where absent. */
static void cell_row_nodes(const zc_remap *p, size_t k, const uint32_t *rows[4])
{
    rows[0] = k > 0 ? held_row(p, k - 1) : NULL;
    rows[1] = held_row(p, k);
    rows[2] = held_row(p, k + 1);
    rows[3] = held_row(p, k + 2);
}

/*
 * What the rows of cell row k (node rows A = k and B = k + 1 loaded, am = k - 1 and
 * bp = k + 2 where they exist) need of each node column n, once per cell row:
 * p->terms[2n + c] = S2 = curvature(am, A, B, bp) of coordinate c, and p->column[n] =
 * ZC_COL_VALID where A and B are valid, | ZC_COL_FINE where the grid also represents the
 * mapping down the column in both coordinates (see curvature).
 */
static void column_terms(zc_remap *p, size_t k)
{
    const uint32_t *const *rows = p->rows;
    size_t n;
    int c;
    cell_row_nodes(p, k, p->rows);
    for (n = 0; n < p->nodes; n++) {
        unsigned char flags = 0;
        if (node_valid(rows[1], n) && node_valid(rows[2], n)) {
            const int have_am = node_valid(rows[0], n), have_bp = node_valid(rows[3], n);
            int risky = 0;
            flags = ZC_COL_VALID | ZC_COL_FINE;
            for (c = 0; c < 2; c++)
                if (!curvature_of(have_am ? &rows[0][2 * n + c] : NULL, &rows[1][2 * n + c],
                                  &rows[2][2 * n + c], have_bp ? &rows[3][2 * n + c] : NULL,
                                  p->shift, &p->terms[2 * n + c], &risky))
                    flags = ZC_COL_VALID;
            if (risky)
                flags |= ZC_COL_RISKY;
        }
        p->column[n] = flags;
    }
    /* across each cell on its two node rows: a cell is interpolated on all of its rows or
       on none (a row-by-row choice left rows just inside the limits beside rows beyond
       them, where the higher terms are largest) */
    for (n = 0; n + 1 < p->nodes; n++) {
        int risky = 0, fine = 1, e;
        if (!(p->column[n] & p->column[n + 1] & ZC_COL_FINE))
            continue;
        for (e = 1; e <= 2; e++) {
            const uint32_t *row = rows[e];
            const int have_am = n > 0 && node_valid(row, n - 1);
            const int have_bp = n + 2 < p->nodes && node_valid(row, n + 2);
            for (c = 0; c < 2; c++) {
                int64_t s2;
                fine &= curvature_of(have_am ? &row[2 * (n - 1) + c] : NULL, &row[2 * n + c],
                                     &row[2 * (n + 1) + c], have_bp ? &row[2 * (n + 2) + c] : NULL,
                                     p->shift, &s2, &risky);
            }
        }
        if (!fine)
            p->column[n] |= ZC_COL_EXACT;
        if (risky)
            p->column[n] |= ZC_COL_RISKY_ACROSS;
    }
    p->terms_row = k;
}

/*
 * Value of node column n at row t (0 .. step-1) of the cell row between node rows a and b,
 * one coordinate c (0: column, 1: row), from the column's term S2:
 *   v = ((h - t) A + t B) / h - t (h - t) S2 / (4 h^2)
 * exact for quadratics in the row direction. Returns 0 when out of range, else 1.
 */
static int vertical(const zc_remap *p, const uint32_t *a, const uint32_t *b, size_t n, int c,
                    uint32_t t, uint32_t *out)
{
    const int64_t h = (int64_t)1 << p->shift;
    const int64_t A = a[2 * n + c], B = b[2 * n + c], S2 = p->terms[2 * n + c];
    /* 4 h^2 v, rounded: no division (nor shift) of a negative number */
    const int64_t num = (A * (h - t) + B * t) * h * 4 - (int64_t)t * (h - t) * S2 + 2 * h * h;
    if (num < 0 || (num >> (2 * p->shift + 2)) >= (int64_t)ZC_NODE_INVALID)
        return 0;
    *out = (uint32_t)(num >> (2 * p->shift + 2));
    return 1;
}

/* A node column's value at row t of the cell row; not fine where the grid does not
   represent the mapping down the column (the cells beside it are then not interpolated,
   see make_run; the value still serves their neighbours' curvature terms). */
static zc_vnode vnode(const zc_remap *p, size_t n, uint32_t t)
{
    zc_vnode v = {0, 0, 0, 0};
    if (n < p->nodes && (p->column[n] & ZC_COL_VALID)) {
        v.valid = vertical(p, p->rows[1], p->rows[2], n, 0, t, &v.x) &&
                  vertical(p, p->rows[1], p->rows[2], n, 1, t, &v.y);
        v.fine = v.valid && (p->column[n] & ZC_COL_FINE);
    }
    return v;
}

/*
 * Forward differences of x(i) = P0 + i (P1 - P0)/h - i (h - i) S2 / (4 h^2) in 2^-32 px:
 *   x(0) = P0 2^16,  dx = ((P1 - P0) 4h - (h - 1) S2) 2^(14 - 2 shift),
 *   ddx = S2 2^(15 - 2 shift)                       (exact: shift <= 6)
 * and the bounds of x over the cell: the chord's ends widened by |S2| / 16 (the largest
 * bulge of the quadratic), in 2^-16 px. Returns 0 if those leave the coordinate range or
 * the grid does not represent the mapping across the cell (curvature).
 */
static ZC_RUN_INLINE int horizontal(const zc_vnode w[4], int c, unsigned shift, int64_t *x0,
                                    int64_t *dx, int64_t *ddx, int64_t *lo, int64_t *hi)
{
    const int64_t h = (int64_t)1 << shift, m = (int64_t)1 << (14 - 2 * shift);
    const int64_t P0 = c ? w[1].y : w[1].x, P1 = c ? w[2].y : w[2].x;
    const int64_t Pm = c ? w[0].y : w[0].x, Pp = c ? w[3].y : w[3].x;
    int64_t S2, bulge;
    if (!curvature(Pm, w[0].valid, P0, P1, Pp, w[3].valid, shift, &S2, NULL))
        return 0;
    bulge = (S2 < 0 ? -S2 : S2) / 16 + 2;
    *x0 = P0 * 65536;
    *dx = ((P1 - P0) * 4 * h - (h - 1) * S2) * m;
    *ddx = S2 * 2 * m;
    *lo = (P0 < P1 ? P0 : P1) - bulge;
    *hi = (P0 < P1 ? P1 : P0) + bulge;
    return *lo >= ((int64_t)1 << 16) && *hi < (int64_t)ZC_NODE_INVALID - ((int64_t)1 << 16);
}

/*
 * Can an output pixel of region row `row`, columns c0 .. c1, sample the source? Its ideal
 * point must lie in p->reach (see source_reach); ideal points are affine in the output.
 */
static int may_sample(const zc_remap *p, size_t row, size_t c0, size_t c1)
{
    zc_real x0, x1, y;
    ideal_source(p, (zc_real)(p->cfg.roi_col + c0), (zc_real)(p->cfg.roi_row + row), &x0, &y);
    ideal_source(p, (zc_real)(p->cfg.roi_col + c1), (zc_real)(p->cfg.roi_row + row), &x1, &y);
    return !(x1 < p->reach[0] || x0 > p->reach[1] || y < p->reach[2] || y > p->reach[3]);
}

/* Fill a run for cell n of region row `row` from the node window
   w = P(n-1), P(n), P(n+1), P(n+2). */
static void make_run(const zc_remap *p, const zc_vnode w[4], size_t n, size_t row, zc_run *run)
{
    const int64_t x_min = (int64_t)ZC_BIAS << 16;
    const int64_t x_end = ((int64_t)ZC_BIAS + (int64_t)p->cfg.src_width - 1) << 16;
    const int64_t y_end = ((int64_t)ZC_BIAS + (int64_t)p->cfg.src_height - 1) << 16;
    const size_t c0 = n << p->shift, c1 = c0 + p->step;
    int64_t xlo, xhi, ylo, yhi;
    run->row = row;
    run->col = c0;
    run->count = (c1 < p->cfg.roi_width ? c1 : p->cfg.roi_width) - c0;
    run->valid = w[1].fine && w[2].fine && !(p->column[n] & ZC_COL_EXACT) &&
                 horizontal(w, 0, p->shift, &run->at.x, &run->at.dx, &run->at.ddx, &xlo, &xhi) &&
                 horizontal(w, 1, p->shift, &run->at.y, &run->at.dy, &run->at.ddy, &ylo, &yhi);
    if (!run->valid) {
        /* a fixed position stepped harmlessly by the loops that ignore it (set field by
           field: a zero struct on the stack would deepen every caller's frame) */
        run->at.x = run->at.dx = run->at.ddx = run->at.y = run->at.dy = run->at.ddy = 0;
        xlo = xhi = ylo = yhi = 0;
    }
    run->exact = !run->valid && may_sample(p, row, c0, c0 + run->count - 1);
    run->inside = run->valid && xlo >= x_min && xhi < x_end && ylo >= x_min && yhi < y_end;
#ifdef ZC_DISPATCH
    run->below_top = run->inside && ylo >= x_min + 65536;
#endif
    /* a pixel's taps are columns floor(x) and floor(x) + 1: all outside when x < -1 or
       x >= W (likewise rows) */
    run->outside = run->valid && (xhi < x_min - 65536 || xlo >= x_end + 65536 ||
                                  yhi < x_min - 65536 || ylo >= y_end + 65536);
}

static void exact_run(const zc_remap *p, const zc_run *r, void *vctx);

/*
 * Split row `row` of the region (its cell row loaded) into runs, one per grid cell from
 * cell n0 on, and hand them to fn up to the first run to be rendered per pixel: that one
 * is left in *run and its cell returned (SIZE_MAX at the row's end). A window of four
 * nodes slides along the row for the curvature terms.
 */
static ZC_NOINLINE size_t walk_row(const zc_remap *p, size_t row, size_t n0, run_fn fn,
                                   void *ctx, zc_run *run)
{
    const size_t k = row >> p->shift;
    const uint32_t t = (uint32_t)(row - (k << p->shift));
    const size_t cells = p->nodes - 1;
    zc_vnode w[4];
    size_t n;
    for (n = 0; n < 4; n++)
        w[n] = vnode(p, n0 + n - 1, t); /* n0 - 1 wraps for n0 = 0: invalid */
    for (n = n0; n < cells && (n << p->shift) < p->cfg.roi_width; n++) {
        make_run(p, w, n, row, run);
        if (run->exact)
            return n;
        fn(p, run, ctx);
        w[0] = w[1];
        w[1] = w[2];
        w[2] = w[3];
        w[3] = vnode(p, n + 3, t);
    }
    return SIZE_MAX;
}

/* Row `row` of the region (its cell row loaded) to fn, the runs the grid cannot represent
   to exact_run (from here: zc_distort_point's frames then come below this frame, not
   below walk_row's and fn's). */
static ZC_NOINLINE void render_row(const zc_remap *p, size_t row, run_fn fn, void *ctx)
{
    zc_run run;
    size_t n = 0;
    while ((n = walk_row(p, row, n, fn, ctx, &run)) != SIZE_MAX) {
        exact_run(p, &run, ctx);
        n++;
    }
}

/* Source pixel index of a position's fixed-point value (may be negative). */
static long pixel_index(uint32_t v)
{
    return (long)(v >> 16) - ZC_BIAS;
}

/* ------------------------------------------------------------------ step choice */

/* Pixel i's value of a stepped component (x, dx, ddx) after i steps: the same integers. */
static int64_t run_at(int64_t x, int64_t dx, int64_t ddx, size_t i)
{
    return x + (int64_t)i * dx + (int64_t)(i * (i - 1) / 2) * ddx;
}

/* Position of pixel i of run r as the sampler uses it (1/256 px), o-xy source pixels. */
static void sampled_at(const zc_run *r, size_t i, zc_real *col, zc_real *row)
{
    *col = (zc_real)((uint32_t)(run_at(r->at.x, r->at.dx, r->at.ddx, i) >> 16) >> 8) / 256 - ZC_BIAS;
    *row = (zc_real)((uint32_t)(run_at(r->at.y, r->at.dy, r->at.ddy, i) >> 16) >> 8) / 256 - ZC_BIAS;
}

/* The run of cell n on region row `row` (its cell row loaded), as walk_row builds it; a
   frame of its own, so that its node window is gone when probe_cell solves the model. */
static ZC_NOINLINE void cell_run(const zc_remap *p, size_t row, size_t n, zc_run *r)
{
    const size_t k = row >> p->shift;
    const uint32_t t = (uint32_t)(row - (k << p->shift));
    zc_vnode w[4];
    size_t i;
    for (i = 0; i < 4; i++)
        w[i] = vnode(p, n + i - 1, t); /* n - 1 wraps for n = 0: out of range, invalid */
    make_run(p, w, n, row, r);
}

/* Does bilinear sampling at source (col, row) read any pixel of the image? */
static int samples_image(const zc_remap *p, zc_real col, zc_real row)
{
    return col > -1 && row > -1 && col < (zc_real)p->cfg.src_width &&
           row < (zc_real)p->cfg.src_height;
}

/*
 * Largest distance between the interpolated and the exact position at the probe points of
 * cell n on region row `row` (its cell row loaded): columns step/4 and 3 step/4 on rows
 * step/4 and 3 step/4 (where the third-order error left by the curvature correction
 * peaks), the centre on the middle row, and the region's first and last columns (where
 * a cell on the edge extrapolates its curvature from one side, the error grows towards
 * them, and where a strip of the source may be all a coarse grid's edge cell samples).
 * The run is built as walk_row builds it. Returns 0 for a cell not interpolated where no
 * pixel can sample the source (the constant), and a negative value for one rendered
 * exactly per pixel (right, but slow: a finer grid may interpolate it) or an interpolated
 * cell straddling a fold in a way that matters (the model is not invertible at a probe
 * point that samples the image).
 */
static ZC_NOINLINE zc_real probe_cell(const zc_remap *p, size_t row, size_t n, int strict)
{
    const size_t q = p->step / 4;
    const uint32_t t = (uint32_t)(row & (p->step - 1));
    zc_run r;
    size_t i;
    zc_real worst = 0;
    cell_run(p, row, n, &r);
    if (strict && r.valid && r.outside) /* no tap in the image: nothing to be wrong about */
        return 0;
    if (!r.valid) /* the constant is right; per-pixel work is right but slow: a finer grid? */
        return r.exact ? -1 : 0;
    for (i = 0; i < r.count; i++) {
        zc_real col, row_e, ic, ir, ec, er, e;
        int st;
        if ((t == 2 * q ? i != 2 * q : (i != q && i != 3 * q)) && r.col + i != 0 &&
            r.col + i + 1 != p->cfg.roi_width)
            continue;
        st = exact_source(p, (zc_real)(p->cfg.roi_col + r.col + i), (zc_real)(p->cfg.roi_row + row),
                          &col, &row_e);
        /* a point beyond a fold is fine if the whole cell samples outside the image */
        if (st != ZC_OK) {
            if (r.outside)
                continue;
            return -1;
        }
        sampled_at(&r, i, &ic, &ir);
        /* both positions sample nothing of the image: the pixel is the constant either way
           (near a fold, where the inverse is steep, the error may be large there) */
        if (!strict && !samples_image(p, col, row_e) && !samples_image(p, ic, ir))
            continue;
        ec = ic - col;
        er = ir - row_e;
        e = ZC_SQRT(ec * ec + er * er);
        if (e > worst)
            worst = e;
    }
    return worst;
}

/*
 * Check the cells of cell row k (loaded, its column terms just computed) where a third
 * difference down a node column or across the cell (column_terms) is beyond half its
 * limit: the probe's points of the cell (probe_cell), strictly (a point counts even where
 * it samples nothing of the image: its error stands for the cell's). The third differences
 * bound a cubic term's error, but near a fold every higher term grows as fast as the third:
 * a sweep of 104 pincushion lenses and output cameras with the fold in view found errors up
 * to 0.031 px without this check, every pixel beyond 0.018 px in a cell with a third
 * difference beyond half the limit. A cell off by more than ZC_REMAP_PROBE_TOL_PX (or whose
 * model is not invertible at a point) is rendered per pixel (ZC_COL_EXACT), which the step
 * probe counts against the step, so the grid gets finer there first.
 */
static ZC_NOINLINE void check_cells(zc_remap *p, size_t k)
{
    const size_t q = p->step / 4;
    size_t n, j;
    for (j = 1; j <= 3 && (k << p->shift) + j * q < p->cfg.roi_height; j++)
        for (n = 0; n + 1 < p->nodes && (n << p->shift) < p->cfg.roi_width; n++) {
            zc_real e;
            if (!((p->column[n] & (ZC_COL_RISKY | ZC_COL_RISKY_ACROSS)) ||
                  (p->column[n + 1] & ZC_COL_RISKY)))
                continue;
            e = probe_cell(p, (k << p->shift) + j * q, n, 1);
            if (e < 0 || e > (zc_real)ZC_REMAP_PROBE_TOL_PX)
                p->column[n] |= ZC_COL_EXACT;
        }
}

/* Load cell row k; check its cells when its column terms are new. */
static ZC_ALWAYS_INLINE void prepare_cell_row(zc_remap *p, size_t k)
{
    if (load_cell_row(p, k))
        check_cells(p, k);
}

/*
 * Does the step 1 << shift keep the interpolation error within tolerance at the probe
 * points of ZC_PROBE_CELLS spread cells (both ends included) of ZC_PROBE_ROWS spread cell
 * rows (first and last included)? Uses the real interpolation over the plan's own slots.
 * Cells straddling a fold count as failing unless `last` (the smallest step: accepted
 * there, as the fold lies outside the lens's image circle and so, in practice, outside
 * the source; at most one such cell's width next to the fold becomes the constant).
 */
static int step_is_fine(zc_remap *p, unsigned shift, int last)
{
    const size_t cy = cells_for(p->cfg.roi_height, shift);
    size_t cells, j, i, n;
    p->shift = shift;
    p->step = 1u << shift;
    p->nodes = cells_for(p->cfg.roi_width, shift) + 1;
    p->node_rows = cy + 1;
    cells = p->nodes - 1;
    /* at least ZC_MIN_CELLS cells across and down but at the smallest step: a region of one
       or two cells is all edge cells, whose curvature is extrapolated from one side (a sweep
       of small sources and output cameras 4 .. 14 x wider than the lens found pixels up to
       215 levels off at steps 32 and 64 without this rule) */
    if (!last && (cells < ZC_MIN_CELLS || cy < ZC_MIN_CELLS))
        return 0;
    for (i = 0; i < ZC_SLOTS; i++) {
        p->slot[i] = p->slot[0] + i * 2 * p->nodes;
        p->slot_row[i] = SIZE_MAX;
    }
    p->terms_row = SIZE_MAX;
    /* last cell row first, so that the slots end up holding the first rows of a frame */
    for (j = ZC_PROBE_ROWS; j-- > 0;) {
        const size_t k = (cy - 1) * j / (ZC_PROBE_ROWS - 1);
        if (j + 1 < ZC_PROBE_ROWS && k == (cy - 1) * (j + 1) / (ZC_PROBE_ROWS - 1))
            continue; /* fewer cell rows than probed rows */
        prepare_cell_row(p, k);
        for (i = 0; i <= 4; i++) { /* the region's first row, step/4 .. 3 step/4, its last */
            const size_t row = i == 0 ? 0 : i < 4 ? (k << shift) + i * (p->step / 4)
                                                  : p->cfg.roi_height - 1;
            if ((i == 0 && k != 0) || (i == 4 && k + 1 != cy))
                continue;
            for (n = 0; n < cells && row < p->cfg.roi_height; n++) {
                zc_real e;
                if (n % (cells / ZC_PROBE_CELLS + 1) != 0 && n + 1 != cells)
                    continue;
                e = probe_cell(p, row, n, 0);
                if (e > (zc_real)ZC_REMAP_PROBE_TOL_PX || (e < 0 && !last))
                    return 0;
            }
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

/*
 * p->reach = {xu min, xu max, yu min, yu max}: a box holding every ideal point whose
 * observed position samples the source, i.e. lies in R = (-1, W) x (-1, H) (o-xy). Such a
 * point is the undistortion u(q) = q - d(q) of its observed position q (zc_distort_point
 * accepts only roots of that), so the box bounds u(R). u is evaluated on a grid of
 * n + 1 = ZC_REACH_SAMPLES points per side of R (spacing w / n, h / n), and the box of the
 * samples widened:
 * - Where u is one-to-one on R and monotone along its sides (at every sample
 *   det(I - J) > 0, 1 - J_xx > 0 and 1 - J_yy > 0, J d's Jacobian), u(R) is a disc bounded
 *   by u of R's border, so its extremes lie there. Along the bottom and top sides xu only
 *   grows: its extremes there are corners, which are samples. Along the left and right
 *   sides xu moves only through J_xy, so between two samples by at most |J_xy| h / (2 n):
 *   with |J_xy| taken as twice the largest at the samples (d is a smooth polynomial at that
 *   scale) and the bound doubled again, xu is widened by 2 |J_xy| h / n, yu likewise by
 *   2 |J_yx| w / n, plus 1 px for Newton's tolerance: a few px for the lenses of the tests.
 * - Otherwise (a fold in the source) by how far u of a point of a grid cell can be from
 *   that of its nearest node, likewise (1 + 2 |J|) (w + h) / n plus 1 px, |J| the largest
 *   row sum of J: about 170 px for the same lenses.
 * Unbounded where d is not finite. Every output pixel in the widening whose cell the grid
 * cannot interpolate is solved per pixel, so the first bound, where it holds, saves up to
 * thousands of Newton solves a frame for output cameras much wider than the lens.
 */
static ZC_NOINLINE void source_reach(zc_remap *p)
{
    const zc_real size[2] = {(zc_real)p->cfg.src_width + 1, (zc_real)p->cfg.src_height + 1};
    const zc_real n = ZC_REACH_SAMPLES - 1, far = ZC_C(1e30);
    zc_real jmax = 0, jcross[2] = {0, 0}, margin;
    int i, k, one_to_one = 1;
    for (k = 0; k < 4; k++)
        p->reach[k] = k & 1 ? -far : far;
    for (i = 0; i < ZC_REACH_SAMPLES * ZC_REACH_SAMPLES; i++) {
        const zc_real q[2] = {-1 + size[0] * (zc_real)(i % ZC_REACH_SAMPLES) / n,
                              -1 + size[1] * (zc_real)(i / ZC_REACH_SAMPLES) / n};
        zc_real d[2], J[4];
        if (zc_distortion(&p->cfg.src_cam, q[0], q[1], d, J) != ZC_OK) {
            jmax = far;
            continue;
        }
        one_to_one &= 1 - J[0] > 0 && 1 - J[3] > 0 && (1 - J[0]) * (1 - J[3]) - J[1] * J[2] > 0;
        for (k = 0; k < 2; k++) {
            const zc_real u = q[k] - d[k], jk = ZC_FABS(J[2 * k]) + ZC_FABS(J[2 * k + 1]);
            if (!ZC_FINITE(u) || !(jk <= far))
                jmax = far; /* unbounded: every ideal point may sample the source */
            else if (jk > jmax)
                jmax = jk;
            if (ZC_FABS(J[k ? 2 : 1]) > jcross[k]) /* J_xy, J_yx */
                jcross[k] = ZC_FABS(J[k ? 2 : 1]);
            if (u < p->reach[2 * k])
                p->reach[2 * k] = u;
            if (u > p->reach[2 * k + 1])
                p->reach[2 * k + 1] = u;
        }
    }
    one_to_one &= jmax < far;
    for (k = 0; k < 4; k++) {
        margin = one_to_one ? 2 * jcross[k / 2] * size[1 - k / 2] / n + 1
                            : (1 + 2 * jmax) * (size[0] + size[1]) / n + 1; /* <= 2e32: finite */
        p->reach[k] += k & 1 ? margin : -margin;
    }
}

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
    zc_remap *p = (zc_remap *)work; /* built in place, copied to *plan when complete */
    const unsigned min_shift = log2_of(ZC_REMAP_MIN_STEP);
    unsigned shift;
    if (plan == NULL || cfg == NULL || work == NULL || !config_ok(cfg))
        return ZC_ERR_INVAL;
    if (((uintptr_t)work & 7) != 0)
        return ZC_ERR_INVAL;
    if (work_size < zc_remap_work_size(cfg->roi_width))
        return ZC_ERR_NOSPACE;
    if (!ZC_FINITE(cfg->src_cam.fx / cfg->dst_cam.fx) || !ZC_FINITE(cfg->src_cam.fy / cfg->dst_cam.fy) ||
        !(cfg->src_cam.fx / cfg->dst_cam.fx > 0) || !(cfg->src_cam.fy / cfg->dst_cam.fy > 0))
        return ZC_ERR_INVAL;
    p->cfg = *cfg;
    p->scale_x = cfg->src_cam.fx / cfg->dst_cam.fx;
    p->scale_y = cfg->src_cam.fy / cfg->dst_cam.fy;
    p->ready = 0;
    p->taps = (unsigned char *)p + plan_bytes();
    p->terms = (int64_t *)((unsigned char *)p->taps + taps_bytes());
    p->slot[0] = (uint32_t *)(p->terms + 2 * max_nodes(cfg->roi_width));
    p->column = (unsigned char *)(p->slot[0] + ZC_SLOTS * 2 * max_nodes(cfg->roi_width));
    source_reach(p);
    for (shift = log2_of(ZC_REMAP_MAX_STEP);; shift--) {
        if (step_is_fine(p, shift, shift == min_shift))
            break;
        if (shift == min_shift)
            return ZC_ERR_NOCONV;
    }
    p->ready = ZC_REMAP_READY;
    *plan = *p; /* its slots point into work, after the copy built there */
    return ZC_OK;
}

/* ------------------------------------------------------------------ rows */

/* What a row's runs go to: the image (xy NULL) or zc_remap_source_coords's positions. */
typedef struct row_ctx {
    const unsigned char *src;
    size_t src_stride;
    unsigned char *dst; /* first pixel of the output row */
    zc_real *xy;
    zc_taps *taps; /* the plan's scratch for inside_u8 */
#ifdef ZC_DISPATCH
    int gather;      /* inside_u8_avx2 may run: AVX2, source offsets within 2^31 */
    long window_max; /* inside_u8_avx2: largest offset of three 16-byte rows in the source */
#endif
} row_ctx;

/* A source pixel of either format, or the constant outside the image. */
static uint32_t any_tap(const zc_remap *p, const row_ctx *c, long x, long y)
{
    const unsigned char *row;
    if (x < 0 || y < 0 || x >= (long)p->cfg.src_width || y >= (long)p->cfg.src_height)
        return p->cfg.outside;
    row = c->src + (size_t)y * c->src_stride;
    return p->cfg.format == ZC_PIXEL_U16 ? ((const uint16_t *)row)[x] : row[x];
}

/* Bilinear blend of four taps with 8-bit weights fx, fy (1/256 px), rounded:
   ((p00 (256 - fx) + p01 fx) (256 - fy) + (p10 (256 - fx) + p11 fx) fy + 2^15) >> 16.
   Every partial sum is non-negative; the total stays below 2^32 for 16-bit taps. */
static uint32_t blend(uint32_t p00, uint32_t p01, uint32_t p10, uint32_t p11, uint32_t fx,
                      uint32_t fy)
{
    const uint32_t top = p00 * (256 - fx) + p01 * fx, bot = p10 * (256 - fx) + p11 * fx;
    return (top * (256 - fy) + bot * fy + 32768) >> 16;
}

/* Output pixel i of the row := v, in the plan's format. */
static void put_pixel(const zc_remap *p, const row_ctx *c, size_t i, uint32_t v)
{
    if (p->cfg.format == ZC_PIXEL_U16)
        ((uint16_t *)c->dst)[i] = (uint16_t)v;
    else
        c->dst[i] = (unsigned char)v;
}

/* Output pixel i of the row from the fixed-point source position (xv, yv), every tap
   checked (the constant outside the image). */
static void sample_at(const zc_remap *p, const row_ctx *c, size_t i, uint32_t xv, uint32_t yv)
{
    const long ix = pixel_index(xv), iy = pixel_index(yv);
    put_pixel(p, c, i,
              blend(any_tap(p, c, ix, iy), any_tap(p, c, ix + 1, iy), any_tap(p, c, ix, iy + 1),
                    any_tap(p, c, ix + 1, iy + 1), (xv >> 8) & 255, (yv >> 8) & 255));
}

/* A run partly outside the source (or near its border): every tap checked. */
static ZC_NOINLINE void border_run(const zc_remap *p, const zc_run *r, const row_ctx *c)
{
    zc_stepper s = r->at;
    size_t i;
    for (i = 0; i < r->count; i++, step_once(&s))
        sample_at(p, c, r->col + i, (uint32_t)(s.x >> 16), (uint32_t)(s.y >> 16));
}

/* A run wholly inside the image, either format: one loop, the bias removed once (16-bit
   runs; on 32-bit ARM 8-bit ones too: the same output as inside_u8). */
static ZC_NOINLINE void inside_any(const zc_remap *p, const zc_run *r, const row_ctx *c)
{
    zc_stepper s = r->at;
    size_t i;
    s.x -= (int64_t)ZC_BIAS << 32;
    s.y -= (int64_t)ZC_BIAS << 32;
    for (i = 0; i < r->count; i++, step_once(&s)) {
        const uint32_t xv = (uint32_t)(s.x >> 16), yv = (uint32_t)(s.y >> 16);
        const unsigned char *r0 = c->src + (yv >> 16) * c->src_stride, *r1 = r0 + c->src_stride;
        const size_t x = xv >> 16;
        uint32_t v;
        if (p->cfg.format == ZC_PIXEL_U16)
            v = blend(((const uint16_t *)r0)[x], ((const uint16_t *)r0)[x + 1],
                      ((const uint16_t *)r1)[x], ((const uint16_t *)r1)[x + 1], (xv >> 8) & 255,
                      (yv >> 8) & 255);
        else
            v = blend(r0[x], r0[x + 1], r1[x], r1[x + 1], (xv >> 8) & 255, (yv >> 8) & 255);
        put_pixel(p, c, r->col + i, v);
    }
}

#ifndef ZC_ONE_SAMPLER
/*
 * An 8-bit run wholly inside the image, ZC_CHUNK pixels at a time in two loops: a gather
 * (positions stepped, the two pixel pairs read as 16-bit values, weights kept) into the
 * plan's tap scratch, then the blend of the chunk, which has no branches and no
 * addresses computed from data, so that the compiler vectorizes it (16-bit lanes: a pair
 * blended across is at most 255 * 256). The bias is removed once, so indexing is shifts.
 */
static ZC_NOINLINE void inside_u8(const zc_run *r, const row_ctx *c)
{
    zc_taps *t = c->taps;
    uint8_t *out = c->dst + r->col;
    const uint8_t *src = c->src; /* locals: the byte stores below could alias *c */
    const size_t stride = c->src_stride;
    zc_stepper s = r->at;
    size_t done, i;
    s.x -= (int64_t)ZC_BIAS << 32;
    s.y -= (int64_t)ZC_BIAS << 32;
    for (done = 0; done < r->count; done += ZC_CHUNK, out += ZC_CHUNK) {
        const size_t n = r->count - done < ZC_CHUNK ? r->count - done : ZC_CHUNK;
        for (i = 0; i < n; i++, step_once(&s)) {
            const uint32_t xv = (uint32_t)(s.x >> 16), yv = (uint32_t)(s.y >> 16);
            const uint8_t *r0 = src + (yv >> 16) * stride + (xv >> 16), *r1 = r0 + stride;
            t->top[i] = (uint16_t)(r0[0] | r0[1] << 8);
            t->bot[i] = (uint16_t)(r1[0] | r1[1] << 8);
            t->fx[i] = (uint8_t)(xv >> 8);
            t->fy[i] = (uint8_t)(yv >> 8);
        }
        for (i = 0; i < n; i++) {
            const uint16_t fx = t->fx[i], fy = t->fy[i], a = t->top[i], b = t->bot[i];
            const uint16_t top = (uint16_t)((a & 255) * (256 - fx) + (a >> 8) * fx);
            const uint16_t bot = (uint16_t)((b & 255) * (256 - fx) + (b >> 8) * fx);
            out[i] = (uint8_t)(((uint32_t)top * (256 - fy) + (uint32_t)bot * fy + 32768) >> 16);
        }
    }
}

#endif

#ifdef ZC_DISPATCH
/* 16 source bytes from p, in both halves of a 256-bit register. */
__attribute__((target("avx2"))) static ZC_ALWAYS_INLINE __m256i window_row(const unsigned char *p)
{
    return _mm256_broadcastsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)p));
}

/*
 * inside_u8 for AVX2, same output bit for bit. Eight pixels per step: the 64-bit positions
 * of each lane advance by exact differences (x(i + 8) - x(i) = 8 dx(i) + 28 ddx, growing by
 * 64 ddx), the same integers as step_once's. The lanes hold pixels 0 1 4 5 and 2 3 6 7 so
 * that taking the low halves of the shifted positions gives pixels 0..7 in order. When the
 * 8 pairs lie within 16 bytes from pixel 0's column - 2, on pixel 0's row or the next
 * (about one source pixel per output pixel, rows changing slowly: nearly always), three
 * 16-byte rows of that window are loaded (c->window_max keeps them inside the source) and
 * each pair is picked by pshufb. Otherwise each pair is read as the top half of a 4-byte
 * hardware gather that ends on the right-hand tap (so nothing past the last tap is read;
 * the two bytes before it exist because every tap is on source row 1 or below:
 * run->below_top); gathers cost about 8 cycles each on the bench's CPU. The blend is
 * blend()'s:
 * top = p00 (256 - fx) + p01 fx (one madd of 16-bit pairs), then
 * top (256 - fy) + bot fy = 256 top + (bot - top) fy. The pixels after the last multiple
 * of 8 go to inside_u8.
 */
__attribute__((target("avx2"))) static ZC_NOINLINE void inside_u8_avx2(const zc_run *r,
                                                                       const row_ctx *c)
{
    const size_t n8 = r->count & ~(size_t)7;
    const int stride = (int)c->src_stride;
    uint8_t *out = c->dst + r->col;
    const int64_t ddx1 = r->at.ddx, ddy1 = r->at.ddy;
    /* the bias removed and 2 px more from x: the gather's offset is that of the pair - 2 */
    const int64_t x0 = r->at.x - ((int64_t)(ZC_BIAS + 2) << 32), dx0 = r->at.dx;
    const int64_t y0 = r->at.y - ((int64_t)ZC_BIAS << 32), dy0 = r->at.dy;
    zc_run tail;
    size_t i;
    {
        const __m256i ddx = _mm256_set1_epi64x(64 * ddx1);
        const __m256i ddy = _mm256_set1_epi64x(64 * ddy1);
        const __m256i vstride = _mm256_set1_epi32(stride), byte = _mm256_set1_epi32(255);
        const __m256i w256 = _mm256_set1_epi32(256), round = _mm256_set1_epi32(32768);
        const __m256i one = _mm256_set1_epi32(1), span_x = _mm256_set1_epi32(12);
        /* per 32-bit lane: window bytes 2 + cx and 3 + cx to 16-bit halves */
        const __m256i pick0 = _mm256_set1_epi32((int)0x80038002u);
        /* per 32-bit lane: bytes 2 and 3 (the pair) to 16-bit halves */
        const __m256i pair = _mm256_setr_epi8(2, -1, 3, -1, 6, -1, 7, -1, 10, -1, 11, -1, 14,
                                              -1, 15, -1, 2, -1, 3, -1, 6, -1, 7, -1, 10, -1,
                                              11, -1, 14, -1, 15, -1);
        /* per 128-bit half: byte 0 of each 32-bit lane to bytes 0..3 */
        const __m256i low = _mm256_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                             -1, -1, 0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1,
                                             -1, -1, -1, -1, -1);
        /* lanes: pixels 0 1 4 5 and 2 3 6 7; x(j) = x0 + j dx + j(j-1)/2 ddx,
           x(j + 8) - x(j) = 8 dx + (8 j + 28) ddx */
#define ZC_AT(v, d, dd, j) ((v) + (j) * (d) + ((j) * ((j)-1) / 2) * (dd))
#define ZC_D8(d, dd, j) (8 * (d) + (8 * (j) + 28) * (dd))
        __m256i xa = _mm256_setr_epi64x(ZC_AT(x0, dx0, ddx1, 0), ZC_AT(x0, dx0, ddx1, 1),
                                        ZC_AT(x0, dx0, ddx1, 4), ZC_AT(x0, dx0, ddx1, 5));
        __m256i xb = _mm256_setr_epi64x(ZC_AT(x0, dx0, ddx1, 2), ZC_AT(x0, dx0, ddx1, 3),
                                        ZC_AT(x0, dx0, ddx1, 6), ZC_AT(x0, dx0, ddx1, 7));
        __m256i ya = _mm256_setr_epi64x(ZC_AT(y0, dy0, ddy1, 0), ZC_AT(y0, dy0, ddy1, 1),
                                        ZC_AT(y0, dy0, ddy1, 4), ZC_AT(y0, dy0, ddy1, 5));
        __m256i yb = _mm256_setr_epi64x(ZC_AT(y0, dy0, ddy1, 2), ZC_AT(y0, dy0, ddy1, 3),
                                        ZC_AT(y0, dy0, ddy1, 6), ZC_AT(y0, dy0, ddy1, 7));
        __m256i dxa = _mm256_setr_epi64x(ZC_D8(dx0, ddx1, 0), ZC_D8(dx0, ddx1, 1),
                                         ZC_D8(dx0, ddx1, 4), ZC_D8(dx0, ddx1, 5));
        __m256i dxb = _mm256_setr_epi64x(ZC_D8(dx0, ddx1, 2), ZC_D8(dx0, ddx1, 3),
                                         ZC_D8(dx0, ddx1, 6), ZC_D8(dx0, ddx1, 7));
        __m256i dya = _mm256_setr_epi64x(ZC_D8(dy0, ddy1, 0), ZC_D8(dy0, ddy1, 1),
                                         ZC_D8(dy0, ddy1, 4), ZC_D8(dy0, ddy1, 5));
        __m256i dyb = _mm256_setr_epi64x(ZC_D8(dy0, ddy1, 2), ZC_D8(dy0, ddy1, 3),
                                         ZC_D8(dy0, ddy1, 6), ZC_D8(dy0, ddy1, 7));
#undef ZC_AT
#undef ZC_D8
        for (i = 0; i < n8; i += 8) {
            /* v >> 16 of each position (bits 16..47), pixels 0..7 */
            const __m256i xv = _mm256_castps_si256(_mm256_shuffle_ps(
                _mm256_castsi256_ps(_mm256_srli_epi64(xa, 16)),
                _mm256_castsi256_ps(_mm256_srli_epi64(xb, 16)), _MM_SHUFFLE(2, 0, 2, 0)));
            const __m256i yv = _mm256_castps_si256(_mm256_shuffle_ps(
                _mm256_castsi256_ps(_mm256_srli_epi64(ya, 16)),
                _mm256_castsi256_ps(_mm256_srli_epi64(yb, 16)), _MM_SHUFFLE(2, 0, 2, 0)));
            /* x - 2 may be negative: arithmetic shift; |x| < 2^15 */
            const __m256i ix = _mm256_srai_epi32(xv, 16), iy = _mm256_srli_epi32(yv, 16);
            const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(iy, vstride), ix);
            const int off0 = _mm256_cvtsi256_si32(off);
            /* columns and rows relative to pixel 0's */
            const __m256i cx =
                _mm256_sub_epi32(ix, _mm256_broadcastd_epi32(_mm256_castsi256_si128(ix)));
            const __m256i cy =
                _mm256_sub_epi32(iy, _mm256_broadcastd_epi32(_mm256_castsi256_si128(iy)));
            const __m256i near = _mm256_and_si256(
                _mm256_cmpeq_epi32(_mm256_min_epu32(cx, span_x), cx),
                _mm256_cmpeq_epi32(_mm256_min_epu32(cy, one), cy));
            __m256i tp, bp, fx, fy, wx, top, bot, v;
            if (off0 <= c->window_max && _mm256_movemask_epi8(near) == -1) {
                /* the 8 pairs lie in 16 bytes from pixel 0's column - 2, on pixel 0's row
                   or the next: three rows of that window, each pair picked by pshufb */
                const unsigned char *w = c->src + off0;
                const __m256i pick =
                    _mm256_add_epi32(_mm256_or_si256(cx, _mm256_slli_epi32(cx, 16)), pick0);
                const __m256i next = _mm256_cmpeq_epi32(cy, one);
                const __m256i t0 = _mm256_shuffle_epi8(window_row(w), pick);
                const __m256i t1 = _mm256_shuffle_epi8(window_row(w + stride), pick);
                const __m256i t2 = _mm256_shuffle_epi8(window_row(w + 2 * (size_t)stride), pick);
                tp = _mm256_blendv_epi8(t0, t1, next);
                bp = _mm256_blendv_epi8(t1, t2, next);
            } else {
                tp = _mm256_shuffle_epi8(
                    _mm256_i32gather_epi32((const int *)(const void *)c->src, off, 1), pair);
                bp = _mm256_shuffle_epi8(_mm256_i32gather_epi32((const int *)(const void *)c->src,
                                                                _mm256_add_epi32(off, vstride), 1),
                                         pair);
            }
            fx = _mm256_and_si256(_mm256_srli_epi32(xv, 8), byte);
            fy = _mm256_and_si256(_mm256_srli_epi32(yv, 8), byte);
            /* 16-bit halves 256 - fx (low) and fx (high) */
            wx = _mm256_add_epi32(_mm256_sub_epi32(_mm256_slli_epi32(fx, 16), fx), w256);
            top = _mm256_madd_epi16(tp, wx);
            bot = _mm256_madd_epi16(bp, wx);
            v = _mm256_srli_epi32(
                _mm256_add_epi32(_mm256_add_epi32(_mm256_slli_epi32(top, 8), round),
                                 _mm256_mullo_epi32(_mm256_sub_epi32(bot, top), fy)),
                16);
            v = _mm256_shuffle_epi8(v, low);
            _mm_storel_epi64((__m128i *)(void *)(out + i),
                             _mm_unpacklo_epi32(_mm256_castsi256_si128(v),
                                                _mm256_extracti128_si256(v, 1)));
            xa = _mm256_add_epi64(xa, dxa);
            xb = _mm256_add_epi64(xb, dxb);
            ya = _mm256_add_epi64(ya, dya);
            yb = _mm256_add_epi64(yb, dyb);
            dxa = _mm256_add_epi64(dxa, ddx);
            dxb = _mm256_add_epi64(dxb, ddx);
            dya = _mm256_add_epi64(dya, ddy);
            dyb = _mm256_add_epi64(dyb, ddy);
        }
    }
    if (n8 == r->count)
        return;
    tail = *r;
    tail.col += n8;
    tail.count -= n8;
    tail.at.x = run_at(r->at.x, r->at.dx, r->at.ddx, n8);
    tail.at.dx = r->at.dx + (int64_t)n8 * r->at.ddx;
    tail.at.y = run_at(r->at.y, r->at.dy, r->at.ddy, n8);
    tail.at.dy = r->at.dy + (int64_t)n8 * r->at.ddy;
    inside_u8(&tail, c);
}
#endif

/* Bilinear sampling of one run: the constant, the fast loops inside the image, or every
   tap checked. */
static void sample_run(const zc_remap *p, const zc_run *r, void *vctx)
{
    const row_ctx *c = (const row_ctx *)vctx;
    size_t i;
    if (!r->valid || r->outside) {
        for (i = r->col; i < r->col + r->count; i++)
            put_pixel(p, c, i, p->cfg.outside);
    } else if (r->inside) {
#ifndef ZC_ONE_SAMPLER
        if (p->cfg.format == ZC_PIXEL_U8) {
#ifdef ZC_DISPATCH
            if (c->gather && r->below_top && r->count >= 8)
                inside_u8_avx2(r, c);
            else
#endif
                inside_u8(r, c);
            return;
        }
#endif
        inside_any(p, r, c);
    } else {
        border_run(p, r, c);
    }
}

/* A position as zc_remap_source_coords gives it: o-xy, or the invalid marker. */
static void coords_of(const zc_remap *p, int valid, uint32_t xv, uint32_t yv, zc_real *o)
{
    if (!valid) {
        o[0] = o[1] = -2 * (zc_real)ZC_REMAP_MAX_DIM;
        return;
    }
    o[0] = (zc_real)(xv >> 8) / 256 - ZC_BIAS;
    o[1] = (zc_real)(p->cfg.src_height - 1) - ((zc_real)(yv >> 8) / 256 - ZC_BIAS);
}

/*
 * A run the grid cannot represent but whose pixels may sample the source: every pixel
 * from its own zc_distort_point position, in the grid's fixed point (so rounded to
 * 1/256 px), sampled like the grid's positions (or written, for zc_remap_source_coords);
 * the constant (the invalid marker) where the model is not invertible or the position is
 * beyond the coordinate limits.
 */
static ZC_NOINLINE void exact_run(const zc_remap *p, const zc_run *r, void *vctx)
{
    const row_ctx *c = (const row_ctx *)vctx;
    size_t i;
    for (i = r->col; i < r->col + r->count; i++) {
        zc_real col, row;
        uint32_t xv = 0, yv = 0;
        if (exact_source(p, (zc_real)(p->cfg.roi_col + i), (zc_real)(p->cfg.roi_row + r->row),
                         &col, &row) == ZC_OK) {
            xv = fixed_of(col);
            yv = fixed_of(row);
        }
        if (xv == 0 || yv == 0)
            xv = yv = 0; /* 16384 px outside: all four taps are the constant */
        if (c->xy != NULL)
            coords_of(p, xv != 0, xv, yv, c->xy + 2 * i);
        else
            sample_at(p, c, i, xv, yv);
    }
}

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
    size_t bpp, src_row, dst_row, src_span, need, r;
    row_ctx ctx;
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
    src_span = span_bytes(plan->cfg.src_height, src_stride, src_row);
    if (src_span == 0 || src_size < src_span)
        return ZC_ERR_NOSPACE;
    need = span_bytes(n_rows, dst_stride, dst_row);
    if (need == 0 || dst_size < need)
        return ZC_ERR_NOSPACE;
    ctx.src = (const unsigned char *)src;
    ctx.src_stride = src_stride;
    ctx.xy = NULL;
    ctx.taps = (zc_taps *)plan->taps;
#ifdef ZC_DISPATCH
    __builtin_cpu_init(); /* idempotent; needed when called before libgcc's constructor */
    ctx.gather = __builtin_cpu_supports("avx2") && plan->cfg.format == ZC_PIXEL_U8 &&
                 src_span <= 0x7fffffff;
    ctx.window_max = ctx.gather ? (long)src_span - 2 * (long)src_stride - 16 : 0;
#endif
    for (r = 0; r < n_rows; r++) {
        ctx.dst = (unsigned char *)dst + r * dst_stride;
        prepare_cell_row(plan, (first_row + r) >> plan->shift);
        render_row(plan, first_row + r, sample_run, &ctx);
    }
    return ZC_OK;
}

/* ------------------------------------------------------------------ coordinates */

/* The position the sampler uses, (v >> 8) / 256 - bias, in o-xy. */
static void coords_run(const zc_remap *p, const zc_run *r, void *vctx)
{
    const row_ctx *c = (const row_ctx *)vctx;
    zc_stepper s = r->at;
    size_t i;
    for (i = 0; i < r->count; i++, step_once(&s))
        coords_of(p, r->valid, (uint32_t)(s.x >> 16), (uint32_t)(s.y >> 16),
                  c->xy + 2 * (r->col + i));
}

int zc_remap_source_coords(zc_remap *plan, size_t row, zc_real *xy, size_t n_xy)
{
    row_ctx ctx;
    if (!plan_ok(plan) || xy == NULL || row >= plan->cfg.roi_height)
        return ZC_ERR_INVAL;
    if (n_xy / 2 < plan->cfg.roi_width)
        return ZC_ERR_NOSPACE;
    ctx.src = NULL;
    ctx.src_stride = 0;
    ctx.dst = NULL;
    ctx.xy = xy;
    ctx.taps = NULL;
#ifdef ZC_DISPATCH
    ctx.gather = 0;
#endif
    prepare_cell_row(plan, row >> plan->shift);
    render_row(plan, row, coords_run, &ctx);
    return ZC_OK;
}
