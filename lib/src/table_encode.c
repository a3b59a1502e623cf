/*
 * Serializer of table images (tables/FORMAT.md): the one writer of the format, used by the
 * host builder (`zoomcal table build`) and by the tests. Little-endian on any host; the
 * result is checked with zc_table_open, so what it writes always opens.
 */
#include <string.h>
#include "zoomcal/table.h"
#include "table_format.h"

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v & 0xFFu);
    p[1] = (unsigned char)((v >> 8) & 0xFFu);
    p[2] = (unsigned char)((v >> 16) & 0xFFu);
    p[3] = (unsigned char)((v >> 24) & 0xFFu);
}

/* IEEE-754 binary64, little-endian, whatever the host's byte order. */
static void put_f64(unsigned char *p, double v)
{
    uint64_t bits;
    int i;
    memcpy(&bits, &v, sizeof bits);
    for (i = 0; i < 8; i++)
        p[i] = (unsigned char)((bits >> (8 * i)) & 0xFFu);
}

static void put_f64s(unsigned char *p, const double *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        put_f64(p + 8 * i, v[i]);
}

/* Provenance section: text, NUL, zero padding to a multiple of 8 (at least 8 bytes). */
static int provenance_section_size(const char *text, uint32_t *size)
{
    const size_t n = text != NULL ? strlen(text) : 0;
    if (n > 0xFFFFFFF0u)
        return 0;
    *size = (uint32_t)((n + 1 + 7) / 8 * 8);
    return 1;
}

static int spec_shape_ok(const zc_table_spec *s)
{
    uint32_t c;
    if (s->zoom == NULL || s->focus == NULL || s->channels == NULL)
        return ZC_ERR_INVAL;
    if (s->n_zoom == 0 || s->n_focus == 0 || s->n_channels == 0 ||
        s->n_channels > ZC_TABLE_MAX_CHANNELS)
        return ZC_ERR_SIZE;
    for (c = 0; c < s->n_channels; c++) {
        if (s->channels[c].name == NULL || s->channels[c].nodes == NULL)
            return ZC_ERR_INVAL;
        if (strlen(s->channels[c].name) >= ZC_TABLE_NAME_SIZE)
            return ZC_ERR_CHANNEL;
    }
    return ZC_OK;
}

int zc_table_encode(const zc_table_spec *spec, void *buf, size_t cap, size_t *size)
{
    unsigned char *b = (unsigned char *)buf;
    uint32_t n_sigma = 0, prov_size, c;
    table_layout lay;
    zc_table check;
    int rc;

    if (spec == NULL || size == NULL)
        return ZC_ERR_INVAL;
    rc = spec_shape_ok(spec);
    if (rc != ZC_OK)
        return rc;
    for (c = 0; c < spec->n_channels; c++)
        n_sigma += spec->channels[c].sigma != NULL;
    if (!provenance_section_size(spec->provenance, &prov_size) ||
        !zc_table_layout(spec->n_zoom, spec->n_focus, spec->n_channels, n_sigma, prov_size,
                         &lay) ||
        lay.total > 0xFFFFFFFFu)
        return ZC_ERR_SIZE;
    *size = lay.total;
    if (buf == NULL)
        return ZC_OK;
    if (((uintptr_t)buf & (ZC_TABLE_ALIGN - 1)) != 0)
        return ZC_ERR_ALIGN;
    if (cap < lay.total)
        return ZC_ERR_NOSPACE;

    memset(b, 0, lay.total);
    memcpy(b + HDR_MAGIC, ZC_TABLE_MAGIC, ZC_TABLE_MAGIC_SIZE);
    put_u32(b + HDR_VERSION, 1u); /* v2 (estimates) is written by the host builder */
    put_u32(b + HDR_TOTAL_SIZE, (uint32_t)lay.total);
    put_u32(b + HDR_N_ZOOM, spec->n_zoom);
    put_u32(b + HDR_N_FOCUS, spec->n_focus);
    put_u32(b + HDR_N_CHANNELS, spec->n_channels);
    put_u32(b + HDR_N_SIGMA, n_sigma);
    put_u32(b + HDR_PROVENANCE_SIZE, prov_size);
    put_f64(b + HDR_BYTE_ORDER, ZC_TABLE_BYTE_ORDER_CHECK);
    put_f64(b + HDR_IMAGE_WIDTH, spec->image_width);
    put_f64(b + HDR_IMAGE_HEIGHT, spec->image_height);
    put_f64(b + HDR_R0, spec->r0);
    put_f64s(b + ZC_TABLE_HEADER_SIZE, spec->zoom, spec->n_zoom);
    put_f64s(b + lay.focus, spec->focus, spec->n_focus);
    n_sigma = 0;
    for (c = 0; c < spec->n_channels; c++) {
        const zc_table_channel_spec *ch = &spec->channels[c];
        unsigned char *d = b + lay.desc + (size_t)c * ZC_TABLE_CHANNEL_DESC_SIZE;
        memcpy(d, ch->name, strlen(ch->name));
        put_u32(d + DESC_SPACE, (uint32_t)ch->space);
        put_u32(d + DESC_SIGMA_SLOT, ch->sigma != NULL ? n_sigma : ZC_TABLE_NO_SIGMA);
        put_f64s(b + lay.nodes + (size_t)c * lay.nodes_per_channel * ZC_TABLE_NODE_WORDS * 8,
                 ch->nodes, lay.nodes_per_channel * ZC_TABLE_NODE_WORDS);
        if (ch->sigma != NULL) {
            put_f64s(b + lay.sigma + (size_t)n_sigma * lay.nodes_per_channel * 8, ch->sigma,
                     lay.nodes_per_channel);
            n_sigma++;
        }
    }
    if (spec->provenance != NULL)
        memcpy(b + lay.provenance, spec->provenance, strlen(spec->provenance));
    put_u32(b + lay.crc, zc_crc32(0, b, lay.crc));
    return zc_table_open(&check, b, lay.total);
}
