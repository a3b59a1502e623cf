/*
 * Zoom/focus tables: in-place validation and bicubic Hermite lookup.
 * The contract is zoomcal/table.h; the byte layout is tables/FORMAT.md.
 */
#include <string.h>
#include "zoomcal/table.h"
#include "zc_math.h"
#include "table_format.h"

#ifdef ZC_REAL_FLOAT
#define TABLE_MIN_NORMAL FLT_MIN
#else
#define TABLE_MIN_NORMAL DBL_MIN
#endif

/* Names of the zc_intrinsics fields, in enum zc_table_field order (no pointers: no relocs). */
static const char field_names[ZC_TABLE_N_FIELDS][3] = {
    "x0", "y0", "fx", "fy", "a1", "a2", "a3", "p1", "p2", "p3",
};

/* Little-endian u32 at p, independent of the host's byte order. */
static uint32_t read_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A double at an 8-aligned offset of the (aligned) image, in host order. */
static double read_f64(const unsigned char *p)
{
    double v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* *acc += a * b * scale, failing (0) on size_t overflow. */
static int size_add_product(size_t *acc, size_t a, size_t b, size_t scale)
{
    size_t p;
    if (a != 0 && b > SIZE_MAX / a)
        return 0;
    p = a * b;
    if (p != 0 && scale > SIZE_MAX / p)
        return 0;
    p *= scale;
    if (p > SIZE_MAX - *acc)
        return 0;
    *acc += p;
    return 1;
}

int zc_table_layout(uint32_t n_zoom, uint32_t n_focus, uint32_t n_channels, uint32_t n_sigma,
                    uint32_t provenance_size, table_layout *l)
{
    size_t at = ZC_TABLE_HEADER_SIZE;
    l->nodes_per_channel = 0;
    if (!size_add_product(&l->nodes_per_channel, n_zoom, n_focus, 1))
        return 0;
    if (!size_add_product(&at, n_zoom, sizeof(double), 1))
        return 0;
    l->focus = at;
    if (!size_add_product(&at, n_focus, sizeof(double), 1))
        return 0;
    l->desc = at;
    if (!size_add_product(&at, n_channels, ZC_TABLE_CHANNEL_DESC_SIZE, 1))
        return 0;
    l->nodes = at;
    if (!size_add_product(&at, l->nodes_per_channel, n_channels,
                          ZC_TABLE_NODE_WORDS * sizeof(double)))
        return 0;
    l->sigma = at;
    if (!size_add_product(&at, l->nodes_per_channel, n_sigma, sizeof(double)))
        return 0;
    l->provenance = at;
    if (!size_add_product(&at, provenance_size, 1, 1))
        return 0;
    l->crc = at;
    if (!size_add_product(&at, TRAILER_SIZE, 1, 1))
        return 0;
    l->total = at;
    return 1;
}

/* A stored double usable as zc_real: finite, and within float range in the float build. */
static int storable(double v)
{
#ifdef ZC_REAL_FLOAT
    return ZC_FINITE(v) && v <= FLT_MAX && v >= -FLT_MAX;
#else
    return ZC_FINITE(v);
#endif
}

/* Axis: finite, strictly increasing, every step finite, and still increasing as zc_real. */
static int axis_valid(const double *a, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        if (!storable(a[i]))
            return 0;
        if (i > 0) {
            const double step = a[i] - a[i - 1];
            if (!(step > 0) || !ZC_FINITE(step))
                return 0;
            if (!((zc_real)a[i] > (zc_real)a[i - 1]) ||
                !ZC_FINITE((zc_real)a[i] - (zc_real)a[i - 1]))
                return 0;
        }
    }
    return 1;
}

static int name_char_ok(unsigned char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/* Name field: 1..15 identifier characters, a NUL, zero padding. Returns its length or 0. */
static size_t name_valid(const unsigned char *name)
{
    size_t n = 0, i;
    while (n < ZC_TABLE_NAME_SIZE && name[n] != 0) {
        if (!name_char_ok(name[n]))
            return 0;
        n++;
    }
    if (n == 0 || n == ZC_TABLE_NAME_SIZE)
        return 0;
    for (i = n; i < ZC_TABLE_NAME_SIZE; i++)
        if (name[i] != 0)
            return 0;
    return n;
}

static int channels_valid(const unsigned char *desc, uint32_t n_channels, uint32_t n_sigma)
{
    uint32_t c, d, next_slot = 0;
    for (c = 0; c < n_channels; c++) {
        const unsigned char *dc = desc + (size_t)c * ZC_TABLE_CHANNEL_DESC_SIZE;
        const uint32_t space = read_u32(dc + DESC_SPACE), slot = read_u32(dc + DESC_SIGMA_SLOT);
        if (name_valid(dc) == 0)
            return 0;
        for (d = 0; d < c; d++)
            if (memcmp(dc, desc + (size_t)d * ZC_TABLE_CHANNEL_DESC_SIZE, ZC_TABLE_NAME_SIZE) == 0)
                return 0;
        if (space != ZC_TABLE_SPACE_VALUE && space != ZC_TABLE_SPACE_LOG)
            return 0;
        if (slot != ZC_TABLE_NO_SIGMA) {
            if (slot != next_slot)
                return 0;
            next_slot++;
        }
    }
    return next_slot == n_sigma;
}

static int values_valid(const double *v, size_t n, int nonnegative)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!storable(v[i]) || (nonnegative && !(v[i] >= 0)))
            return 0;
    return 1;
}

/* Provenance section: NUL-terminated text, zero bytes after the NUL. *len = strlen. */
static int provenance_valid(const unsigned char *p, size_t size, size_t *len)
{
    size_t n = 0, i;
    while (n < size && p[n] != 0)
        n++;
    if (n == size)
        return 0;
    for (i = n; i < size; i++)
        if (p[i] != 0)
            return 0;
    *len = n;
    return 1;
}

int zc_table_open(zc_table *t, const void *buf, size_t len)
{
    const unsigned char *b = (const unsigned char *)buf;
    uint32_t n_zoom, n_focus, n_channels, n_sigma, prov_size, total;
    table_layout lay;
    double width, height, r0;
    zc_table v;
    int f;
    uint32_t c;

    if (t == NULL || buf == NULL)
        return ZC_ERR_INVAL;
    if (((uintptr_t)buf & (ZC_TABLE_ALIGN - 1)) != 0)
        return ZC_ERR_ALIGN;
    if (len < ZC_TABLE_HEADER_SIZE)
        return ZC_ERR_TRUNCATED;
    if (memcmp(b + HDR_MAGIC, ZC_TABLE_MAGIC, ZC_TABLE_MAGIC_SIZE) != 0)
        return ZC_ERR_MAGIC;
    if (read_u32(b + HDR_VERSION) - 1u > ZC_TABLE_VERSION - 1u) /* 1 .. ZC_TABLE_VERSION */
        return ZC_ERR_VERSION;
    if (read_f64(b + HDR_BYTE_ORDER) != ZC_TABLE_BYTE_ORDER_CHECK)
        return ZC_ERR_BYTEORDER;

    total = read_u32(b + HDR_TOTAL_SIZE);
    n_zoom = read_u32(b + HDR_N_ZOOM);
    n_focus = read_u32(b + HDR_N_FOCUS);
    n_channels = read_u32(b + HDR_N_CHANNELS);
    n_sigma = read_u32(b + HDR_N_SIGMA);
    prov_size = read_u32(b + HDR_PROVENANCE_SIZE);
    v.n_interp = read_u32(b + HDR_N_INTERP); /* v1: reserved, 0 */
    if (n_zoom == 0 || n_focus == 0 || n_channels == 0 || n_channels > ZC_TABLE_MAX_CHANNELS ||
        n_sigma > n_channels || prov_size < 8 || prov_size % 8 != 0 ||
        (v.n_interp != 0 && (read_u32(b + HDR_VERSION) == 1u || v.n_interp != n_channels)))
        return ZC_ERR_SIZE;
    /* The interpolation errors are stored as sigma slots n_sigma .. n_sigma + n_interp - 1. */
    v.n_sigma = n_sigma;
    n_sigma += v.n_interp;
    if (!zc_table_layout(n_zoom, n_focus, n_channels, n_sigma, prov_size, &lay) ||
        lay.total != total)
        return ZC_ERR_SIZE;
    if (len < total)
        return ZC_ERR_TRUNCATED;
    if (read_u32(b + lay.crc + 4) != 0)
        return ZC_ERR_SIZE;
    if (zc_crc32(0, b, lay.crc) != read_u32(b + lay.crc))
        return ZC_ERR_CRC;

    v.image = b;
    v.size = total;
    v.n_zoom = n_zoom;
    v.n_focus = n_focus;
    v.n_channels = n_channels;
    v.zoom = (const double *)(const void *)(b + ZC_TABLE_HEADER_SIZE);
    v.focus = (const double *)(const void *)(b + lay.focus);
    v.channels = b + lay.desc;
    v.nodes = (const double *)(const void *)(b + lay.nodes);
    v.sigma = n_sigma ? (const double *)(const void *)(b + lay.sigma) : NULL;
    v.provenance = (const char *)(b + lay.provenance);

    if (!axis_valid(v.zoom, n_zoom) || !axis_valid(v.focus, n_focus))
        return ZC_ERR_AXIS;
    width = read_f64(b + HDR_IMAGE_WIDTH);
    height = read_f64(b + HDR_IMAGE_HEIGHT);
    r0 = read_f64(b + HDR_R0);
    if (!storable(width) || !storable(height) || !storable(r0) || !(width >= 0) ||
        !(height >= 0) || !(r0 > 0))
        return ZC_ERR_VALUE;
    if (!values_valid(v.nodes, lay.nodes_per_channel * n_channels * ZC_TABLE_NODE_WORDS, 0))
        return ZC_ERR_VALUE;
    if (n_sigma && !values_valid(v.sigma, lay.nodes_per_channel * n_sigma, 1))
        return ZC_ERR_VALUE;
    if (!provenance_valid(b + lay.provenance, prov_size, &v.provenance_len))
        return ZC_ERR_VALUE;
    if (!channels_valid(v.channels, n_channels, v.n_sigma))
        return ZC_ERR_CHANNEL;

    v.image_width = (zc_real)width;
    v.image_height = (zc_real)height;
    v.r0 = (zc_real)r0;
    for (f = 0; f < ZC_TABLE_N_FIELDS; f++) {
        v.field_channel[f] = -1;
        for (c = 0; c < n_channels; c++) {
            const unsigned char *name = v.channels + (size_t)c * ZC_TABLE_CHANNEL_DESC_SIZE;
            if (name[0] == field_names[f][0] && name[1] == field_names[f][1] && name[2] == 0)
                v.field_channel[f] = (signed char)c;
        }
    }
    *t = v;
    return ZC_OK;
}

/*
 * Where a setting falls on one axis: the cell's first node `i`, the offset d = x - a[i]
 * (0 below the axis), the cell width h (0 on a one-node axis) and whether x is at or beyond
 * the last node (local coordinate exactly 1). Sets *clamped when the setting was outside the
 * axis (or, on a one-node axis, not equal to its node).
 */
typedef struct axis_pos {
    size_t i;
    zc_real d, h;
    int at_end;
} axis_pos;

static inline axis_pos locate(const double *a, uint32_t n, zc_real x, int *clamped)
{
    axis_pos p;
    size_t lo = 0, hi;
    p.i = 0;
    p.d = 0;
    p.h = 0;
    p.at_end = 0;
    if (n == 1) {
        if (x != (zc_real)a[0])
            *clamped = 1;
        return p;
    }
    hi = (size_t)n - 1;
    if (x <= (zc_real)a[0]) {
        if (x < (zc_real)a[0])
            *clamped = 1;
    } else if (x >= (zc_real)a[hi]) {
        if (x > (zc_real)a[hi])
            *clamped = 1;
        p.i = hi - 1;
        p.at_end = 1;
    } else {
        /* a[0] < x < a[hi]: the last cell start a[lo] <= x, found without data-dependent
           branches (random settings would mispredict them): a count on short axes, else a
           bisection whose steps depend only on n (the compare becomes a select). */
        if (hi <= 16) {
            /* Short axis (the usual case): count the interior nodes <= x; the compares are
               independent of each other, so they run in parallel. */
            size_t k;
            for (k = 1; k < hi; k++)
                lo += (zc_real)a[k] <= x;
        } else {
            size_t len = hi;
            while (len > 1) {
                const size_t half = len / 2;
                lo = (zc_real)a[lo + half] <= x ? lo + half : lo;
                len -= half;
            }
        }
        p.i = lo;
        p.d = x - (zc_real)a[lo];
    }
    p.h = (zc_real)a[p.i + 1] - (zc_real)a[p.i];
    return p;
}

/*
 * Local coordinates sz = dz / hz, sf = df / hf in [0, 1] with one division when the product
 * of the widths is a normal number (a division costs as much as the rest of the setup); a
 * one-node axis has s = 0, the last node s = 1 exactly.
 */
static inline void local_coordinates(const axis_pos *pz, const axis_pos *pf, zc_real *sz, zc_real *sf)
{
    const zc_real hz = pz->h > 0 ? pz->h : 1, hf = pf->h > 0 ? pf->h : 1, prod = hz * hf;
    if (ZC_FINITE(prod) && prod >= TABLE_MIN_NORMAL) {
        const zc_real inv = 1 / prod;
        *sz = pz->d * hf * inv;
        *sf = pf->d * hz * inv;
    } else {
        *sz = pz->d / hz;
        *sf = pf->d / hf;
    }
    *sz = pz->at_end ? 1 : (*sz > 1 ? 1 : *sz); /* > 1 only by rounding */
    *sf = pf->at_end ? 1 : (*sf > 1 ? 1 : *sf);
}

/*
 * Hermite weights on one axis, for the values at the cell's two nodes (v0, v1) and for their
 * derivatives with the cell width h folded in (d0, d1):
 *   H0 = 2s^3 - 3s^2 + 1, H1 = 1 - H0, h K0 = h (s^3 - 2s^2 + s), h K1 = h (s^3 - s^2).
 * On a one-node axis (h == 0, s == 0) they are (1, 0, 0, 0).
 */
typedef struct hermite {
    zc_real v0, v1, d0, d1;
} hermite;

static inline hermite hermite_weights(zc_real s, zc_real h)
{
    const zc_real s2 = s * s, s3 = s2 * s;
    hermite w;
    w.v1 = 3 * s2 - 2 * s3;
    w.v0 = 1 - w.v1;
    w.d0 = h * (s3 - 2 * s2 + s);
    w.d1 = h * (s3 - s2);
    return w;
}

/*
 * A located setting: the cell's corner node indices and the 16 patch weights, computed once
 * per lookup and shared by every channel. w[k][q] multiplies word q of corner k's node data.
 */
typedef struct cell {
    size_t corner[4];            /* node index of (i,j), (i,j+1), (i+1,j), (i+1,j+1) */
    zc_real w[4][4];
    zc_real tz, tf;              /* local coordinates, for bilinear sigma */
} cell;

static inline int locate_cell(const zc_table *t, zc_real zoom, zc_real focus, cell *c)
{
    int clamped = 0;
    axis_pos pz, pf;
    hermite z, f;
    size_t base;
    if (!ZC_FINITE(zoom) || !ZC_FINITE(focus))
        return ZC_ERR_INVAL;
    pz = locate(t->zoom, t->n_zoom, zoom, &clamped);
    pf = locate(t->focus, t->n_focus, focus, &clamped);
    local_coordinates(&pz, &pf, &c->tz, &c->tf);
    z = hermite_weights(c->tz, pz.h);
    f = hermite_weights(c->tf, pf.h);
    /* A one-node axis has no second node: its corners repeat the first (with weight 0). */
    base = pz.i * t->n_focus + pf.i;
    c->corner[0] = base;
    c->corner[1] = base + (t->n_focus > 1);
    c->corner[2] = base + (t->n_zoom > 1 ? (size_t)t->n_focus : 0);
    c->corner[3] = c->corner[2] + (t->n_focus > 1);
    /* Node words g, dg/dzoom, dg/dfocus, d2g/dzoom dfocus (table.h) of corner (a, b) are
       weighted Ha Hb, h Ka Hb, k Ha Kb, h k Ka Kb. Scalars, not arrays: a vector load of two
       separately stored halves would stall on store forwarding. */
    c->w[0][0] = z.v0 * f.v0;
    c->w[0][1] = z.d0 * f.v0;
    c->w[0][2] = z.v0 * f.d0;
    c->w[0][3] = z.d0 * f.d0;
    c->w[1][0] = z.v0 * f.v1;
    c->w[1][1] = z.d0 * f.v1;
    c->w[1][2] = z.v0 * f.d1;
    c->w[1][3] = z.d0 * f.d1;
    c->w[2][0] = z.v1 * f.v0;
    c->w[2][1] = z.d1 * f.v0;
    c->w[2][2] = z.v1 * f.d0;
    c->w[2][3] = z.d1 * f.d0;
    c->w[3][0] = z.v1 * f.v1;
    c->w[3][1] = z.d1 * f.v1;
    c->w[3][2] = z.v1 * f.d1;
    c->w[3][3] = z.d1 * f.d1;
    return clamped ? ZC_WARN_CLAMPED : ZC_OK;
}

/*
 * The 16-term bicubic Hermite patch (table.h) of one channel in its stored space: the dot
 * product of the cell's weights with its four corners' node data.
 * On a degenerate axis the corner indices repeat the single node and its weights are 0, so
 * its derivatives (finite, validated) contribute nothing.
 */
/* The node data of corner k of a located cell, in one channel. */
static const double *corner_node(const zc_table *t, const cell *c, uint32_t channel, int k)
{
    return t->nodes + ((size_t)channel * t->n_zoom * t->n_focus + c->corner[k]) * ZC_TABLE_NODE_WORDS;
}

#if defined(__GNUC__) && defined(__SSE2__) && !defined(ZC_REAL_FLOAT)
/* Two doubles in one register (GCC/clang vector extension, SSE2 hosts): the same sums as the
   portable version below, in the same order, kept in registers; with plain arrays the
   compiler's vectorized sums go through the stack and stall on store forwarding. */
typedef double table_v2 __attribute__((vector_size(16)));

static table_v2 load_v2(const double *p)
{
    table_v2 v;
    memcpy(&v, p, sizeof v);
    return v;
}

static zc_real patch(const zc_table *t, const cell *c, uint32_t channel)
{
    const double *n0 = corner_node(t, c, channel, 0), *n1 = corner_node(t, c, channel, 1);
    const double *n2 = corner_node(t, c, channel, 2), *n3 = corner_node(t, c, channel, 3);
    /* lo: words 0, 1; hi: words 2, 3 */
    const table_v2 lo = (load_v2(c->w[0]) * load_v2(n0) + load_v2(c->w[1]) * load_v2(n1)) +
                        (load_v2(c->w[2]) * load_v2(n2) + load_v2(c->w[3]) * load_v2(n3));
    const table_v2 hi =
        (load_v2(c->w[0] + 2) * load_v2(n0 + 2) + load_v2(c->w[1] + 2) * load_v2(n1 + 2)) +
        (load_v2(c->w[2] + 2) * load_v2(n2 + 2) + load_v2(c->w[3] + 2) * load_v2(n3 + 2));
    const table_v2 sum = lo + hi;
    return sum[0] + sum[1];
}
#else
static zc_real patch(const zc_table *t, const cell *c, uint32_t channel)
{
    const double *n0 = corner_node(t, c, channel, 0), *n1 = corner_node(t, c, channel, 1);
    const double *n2 = corner_node(t, c, channel, 2), *n3 = corner_node(t, c, channel, 3);
    zc_real sum[ZC_TABLE_NODE_WORDS];
    int q;
    /* Word by word across the corners: four independent sums, each a two-level tree. */
    for (q = 0; q < ZC_TABLE_NODE_WORDS; q++)
        sum[q] = (c->w[0][q] * (zc_real)n0[q] + c->w[1][q] * (zc_real)n1[q]) +
                 (c->w[2][q] * (zc_real)n2[q] + c->w[3][q] * (zc_real)n3[q]);
    return (sum[0] + sum[2]) + (sum[1] + sum[3]);
}
#endif

static uint32_t channel_space(const zc_table *t, uint32_t channel)
{
    return read_u32(t->channels + (size_t)channel * ZC_TABLE_CHANNEL_DESC_SIZE + DESC_SPACE);
}

/* Channel value at a located cell, mapped back from its space; ZC_ERR_VALUE if not finite. */
static inline int channel_value(const zc_table *t, const cell *c, uint32_t channel,
                                zc_real *value)
{
    zc_real g = patch(t, c, channel);
    if (channel_space(t, channel) == ZC_TABLE_SPACE_LOG)
        g = ZC_EXP(g);
    /* fx and fy are focal lengths: a value channel of that name interpolating to <= 0 (a
       bad node, an overshoot) is an error, never a result. */
    if (!ZC_FINITE(g) || (!(g > 0) && ((int)channel == t->field_channel[ZC_TABLE_FIELD_FX] ||
                                       (int)channel == t->field_channel[ZC_TABLE_FIELD_FY])))
        return ZC_ERR_VALUE;
    *value = g;
    return ZC_OK;
}

static int channel_ok(const zc_table *t, int channel)
{
    return channel >= 0 && (uint32_t)channel < t->n_channels;
}

int zc_table_eval(const zc_table *t, int channel, zc_real zoom, zc_real focus, zc_real *value)
{
    cell c;
    int st, rc;
    if (t == NULL || value == NULL)
        return ZC_ERR_INVAL;
    if (!channel_ok(t, channel))
        return ZC_ERR_CHANNEL;
    st = locate_cell(t, zoom, focus, &c);
    if (st < 0)
        return st;
    rc = channel_value(t, &c, (uint32_t)channel, value);
    return rc < 0 ? rc : st;
}

int zc_table_eval_all(const zc_table *t, zc_real zoom, zc_real focus, zc_real *values,
                      size_t n_values)
{
    zc_real tmp[ZC_TABLE_MAX_CHANNELS];
    cell c;
    int st;
    uint32_t ch;
    if (t == NULL || values == NULL)
        return ZC_ERR_INVAL;
    if (n_values < t->n_channels)
        return ZC_ERR_NOSPACE;
    st = locate_cell(t, zoom, focus, &c);
    if (st < 0)
        return st;
    /* Into a local buffer first, so that on error nothing is written. */
    for (ch = 0; ch < t->n_channels; ch++) {
        const int rc = channel_value(t, &c, ch, &tmp[ch]);
        if (rc < 0)
            return rc;
    }
    for (ch = 0; ch < t->n_channels; ch++)
        values[ch] = tmp[ch];
    return st;
}

int zc_table_lookup(const zc_table *t, zc_real zoom, zc_real focus, zc_intrinsics *out)
{
    zc_real v[ZC_TABLE_N_FIELDS];
    zc_intrinsics r;
    cell c;
    int st, f;
    if (t == NULL || out == NULL)
        return ZC_ERR_INVAL;
    if (t->field_channel[ZC_TABLE_FIELD_FX] < 0 && t->field_channel[ZC_TABLE_FIELD_FY] < 0)
        return ZC_ERR_CHANNEL;
    if ((t->field_channel[ZC_TABLE_FIELD_X0] < 0 || t->field_channel[ZC_TABLE_FIELD_Y0] < 0) &&
        !(t->image_width > 0 && t->image_height > 0))
        return ZC_ERR_CHANNEL;
    st = locate_cell(t, zoom, focus, &c);
    if (st < 0)
        return st;
    for (f = 0; f < ZC_TABLE_N_FIELDS; f++) {
        v[f] = 0;
        if (t->field_channel[f] >= 0) {
            const int rc = channel_value(t, &c, (uint32_t)t->field_channel[f], &v[f]);
            if (rc < 0)
                return rc;
        }
    }
    /* Defaults of fields without a channel (table.h). */
    if (t->field_channel[ZC_TABLE_FIELD_FX] < 0)
        v[ZC_TABLE_FIELD_FX] = v[ZC_TABLE_FIELD_FY];
    if (t->field_channel[ZC_TABLE_FIELD_FY] < 0)
        v[ZC_TABLE_FIELD_FY] = v[ZC_TABLE_FIELD_FX];
    if (t->field_channel[ZC_TABLE_FIELD_X0] < 0)
        v[ZC_TABLE_FIELD_X0] = (t->image_width - 1) / 2;
    if (t->field_channel[ZC_TABLE_FIELD_Y0] < 0)
        v[ZC_TABLE_FIELD_Y0] = (t->image_height - 1) / 2;
    r.x0 = v[ZC_TABLE_FIELD_X0];
    r.y0 = v[ZC_TABLE_FIELD_Y0];
    r.fx = v[ZC_TABLE_FIELD_FX];
    r.fy = v[ZC_TABLE_FIELD_FY];
    r.r0 = t->r0;
    r.a1 = v[ZC_TABLE_FIELD_A1];
    r.a2 = v[ZC_TABLE_FIELD_A2];
    r.a3 = v[ZC_TABLE_FIELD_A3];
    r.p1 = v[ZC_TABLE_FIELD_P1];
    r.p2 = v[ZC_TABLE_FIELD_P2];
    r.p3 = v[ZC_TABLE_FIELD_P3];
    if (zc_intrinsics_check(&r) != ZC_OK)
        return ZC_ERR_VALUE;
    *out = r;
    return st;
}

int zc_table_lookup_fields(const zc_table *t, unsigned *mask)
{
    unsigned m = 0;
    int f;
    if (t == NULL || mask == NULL)
        return ZC_ERR_INVAL;
    for (f = 0; f < ZC_TABLE_N_FIELDS; f++)
        if (t->field_channel[f] >= 0)
            m |= ZC_TABLE_FIELD_BIT(f);
    *mask = m;
    return ZC_OK;
}

/* Bilinear in the node values of sigma slot `slot` (a degenerate axis has tz or tf = 0). */
static int slot_bilinear(const zc_table *t, uint32_t slot, zc_real zoom, zc_real focus,
                         zc_real *out)
{
    const double *s;
    cell c;
    zc_real z0, z1;
    const int st = locate_cell(t, zoom, focus, &c);
    if (st < 0)
        return st;
    s = t->sigma + (size_t)slot * t->n_zoom * t->n_focus;
    z0 = (1 - c.tf) * (zc_real)s[c.corner[0]] + c.tf * (zc_real)s[c.corner[1]];
    z1 = (1 - c.tf) * (zc_real)s[c.corner[2]] + c.tf * (zc_real)s[c.corner[3]];
    z0 = (1 - c.tz) * z0 + c.tz * z1;
    if (!ZC_FINITE(z0))
        return ZC_ERR_VALUE; /* rounding beyond the largest zc_real */
    *out = z0;
    return st;
}

int zc_table_sigma(const zc_table *t, int channel, zc_real zoom, zc_real focus, zc_real *sigma)
{
    uint32_t slot;
    if (t == NULL || sigma == NULL)
        return ZC_ERR_INVAL;
    if (!channel_ok(t, channel))
        return ZC_ERR_CHANNEL;
    slot = read_u32(t->channels + (size_t)channel * ZC_TABLE_CHANNEL_DESC_SIZE + DESC_SIGMA_SLOT);
    if (slot == ZC_TABLE_NO_SIGMA)
        return ZC_ERR_NOSIGMA;
    return slot_bilinear(t, slot, zoom, focus, sigma);
}

int zc_table_interp_error(const zc_table *t, int channel, zc_real zoom, zc_real focus,
                          zc_real *error)
{
    if (t == NULL || error == NULL)
        return ZC_ERR_INVAL;
    if (!channel_ok(t, channel))
        return ZC_ERR_CHANNEL;
    if (t->n_interp == 0)
        return ZC_ERR_NOSIGMA;
    return slot_bilinear(t, t->n_sigma + (uint32_t)channel, zoom, focus, error);
}

int zc_table_channel(const zc_table *t, const char *name, int *channel)
{
    uint32_t c;
    if (t == NULL || name == NULL || channel == NULL)
        return ZC_ERR_INVAL;
    for (c = 0; c < t->n_channels; c++) {
        const char *n = (const char *)(t->channels + (size_t)c * ZC_TABLE_CHANNEL_DESC_SIZE);
        if (strncmp(n, name, ZC_TABLE_NAME_SIZE) == 0) {
            *channel = (int)c;
            return ZC_OK;
        }
    }
    return ZC_ERR_CHANNEL;
}

int zc_table_channel_info(const zc_table *t, int channel, const char **name,
                          zc_table_space *space, int *has_sigma)
{
    const unsigned char *d;
    if (t == NULL)
        return ZC_ERR_INVAL;
    if (!channel_ok(t, channel))
        return ZC_ERR_CHANNEL;
    d = t->channels + (size_t)channel * ZC_TABLE_CHANNEL_DESC_SIZE;
    if (name != NULL)
        *name = (const char *)d;
    if (space != NULL)
        *space = read_u32(d + DESC_SPACE) == ZC_TABLE_SPACE_LOG ? ZC_TABLE_SPACE_LOG
                                                               : ZC_TABLE_SPACE_VALUE;
    if (has_sigma != NULL)
        *has_sigma = read_u32(d + DESC_SIGMA_SLOT) != ZC_TABLE_NO_SIGMA;
    return ZC_OK;
}

int zc_table_axes(const zc_table *t, const double **zoom, size_t *n_zoom, const double **focus,
                  size_t *n_focus)
{
    if (t == NULL)
        return ZC_ERR_INVAL;
    if (zoom != NULL)
        *zoom = t->zoom;
    if (n_zoom != NULL)
        *n_zoom = t->n_zoom;
    if (focus != NULL)
        *focus = t->focus;
    if (n_focus != NULL)
        *n_focus = t->n_focus;
    return ZC_OK;
}

int zc_table_provenance(const zc_table *t, const char **text, size_t *len)
{
    if (t == NULL || text == NULL)
        return ZC_ERR_INVAL;
    *text = t->provenance;
    if (len != NULL)
        *len = t->provenance_len;
    return ZC_OK;
}
