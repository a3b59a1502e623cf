/* Internal: byte layout of a v1 or v2 table image (tables/FORMAT.md). Not installed. */
#ifndef ZOOMCAL_TABLE_FORMAT_H
#define ZOOMCAL_TABLE_FORMAT_H

#include "zoomcal/table.h"

/* Byte offsets of the header fields. */
enum {
    HDR_MAGIC = 0,
    HDR_VERSION = 8,
    HDR_TOTAL_SIZE = 12,
    HDR_N_ZOOM = 16,
    HDR_N_FOCUS = 20,
    HDR_N_CHANNELS = 24,
    HDR_N_SIGMA = 28,
    HDR_PROVENANCE_SIZE = 32,
    HDR_RESERVED = 36, /* v1: reserved, 0 */
    HDR_N_INTERP = 36, /* v2: channels with interpolation-error estimates, 0 or all */
    HDR_BYTE_ORDER = 40,
    HDR_IMAGE_WIDTH = 48,
    HDR_IMAGE_HEIGHT = 56,
    HDR_R0 = 64
};
/* Channel descriptor: name[16], u32 space, u32 sigma slot. */
enum { DESC_SPACE = 16, DESC_SIGMA_SLOT = 20 };
/* The image ends with the CRC-32 (u32) and four zero bytes. */
enum { TRAILER_SIZE = 8 };

/* Offsets of the sections that follow the header, for given counts. */
typedef struct table_layout {
    size_t nodes_per_channel; /* n_zoom * n_focus */
    size_t focus, desc, nodes, sigma, provenance, crc, total;
} table_layout;

/*
 * Computes the layout; 0 when a size overflows size_t (the counts are not range-checked
 * here). The zoom axis starts at ZC_TABLE_HEADER_SIZE.
 */
int zc_table_layout(uint32_t n_zoom, uint32_t n_focus, uint32_t n_channels, uint32_t n_sigma,
                    uint32_t provenance_size, table_layout *l);

#endif
