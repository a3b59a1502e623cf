/*
 * Sizes and set-up shared by the host generator (gen_vectors.c) and the Cortex-M test
 * (target_main.c) of `make qemu-test`.
 */
#ifndef ZOOMCAL_QEMU_VECTORS_DEF_H
#define ZOOMCAL_QEMU_VECTORS_DEF_H

#include <string.h>
#include "zoomcal/zoomcal.h"

#define QV_N_CAMS 3
#define QV_N_POSES 3
#define QV_N_POINTS 8
#define QV_N_PROJ (QV_N_CAMS * QV_N_POSES * QV_N_POINTS)

/* remap: a 64 x 48 source, output of the same size with a shorter focal length (wider
   view, so part of it lies outside the source), region of interest 56 x 40 at (4, 3) */
#define QV_IMG_W 64
#define QV_IMG_H 48
#define QV_ROI_COL 4
#define QV_ROI_ROW 3
#define QV_ROI_W 56
#define QV_ROI_H 40
#define QV_DST_F 55.0
#define QV_OUTSIDE_U8 9
#define QV_OUTSIDE_U16 60000

/* table: settings (zoom, focus) looked up in tables/kth-table10 (axes 1..32 x 1..22):
   nodes, cell interiors, and outside both axes (clamped) */
#define QV_N_SETTINGS 10
static const float qv_settings[QV_N_SETTINGS][2] = {
    {1, 1}, {32, 22}, {12, 16}, {7.5f, 10.25f}, {20.25f, 3.75f},
    {2.125f, 21.5f}, {16, 19}, {0, 5}, {40, 30}, {27.5f, -3}};

static inline void qv_remap_config(zc_remap_config *c, int format)
{
    memset(c, 0, sizeof *c);
    c->src_width = c->dst_width = QV_IMG_W;
    c->src_height = c->dst_height = QV_IMG_H;
    c->roi_col = QV_ROI_COL;
    c->roi_row = QV_ROI_ROW;
    c->roi_width = QV_ROI_W;
    c->roi_height = QV_ROI_H;
    c->format = format;
}

#endif
