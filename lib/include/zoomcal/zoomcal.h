/*
 * libzoomcal umbrella header: the on-board runtime of zoomcal.
 * C99, libm only, no heap, no stdio, no mutable globals.
 */
#ifndef ZOOMCAL_ZOOMCAL_H
#define ZOOMCAL_ZOOMCAL_H

#include "zoomcal/status.h"
#include "zoomcal/model.h"
#include "zoomcal/table.h"
#include "zoomcal/remap.h"

#define ZOOMCAL_VERSION_MAJOR 0
#define ZOOMCAL_VERSION_MINOR 1
#define ZOOMCAL_VERSION_PATCH 0
#define ZOOMCAL_VERSION_STRING "0.1.0"

#endif /* ZOOMCAL_ZOOMCAL_H */
