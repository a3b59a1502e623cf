/* Internal: libm names for zc_real. Not installed. */
#ifndef ZOOMCAL_ZC_MATH_H
#define ZOOMCAL_ZC_MATH_H

#include <math.h>
#include <float.h>
#include "zoomcal/model.h"

#ifdef ZC_REAL_FLOAT
#define ZC_SQRT sqrtf
#define ZC_SIN sinf
#define ZC_COS cosf
#define ZC_ATAN2 atan2f
#define ZC_FABS fabsf
#define ZC_FLOOR floorf
#define ZC_LOG logf
#define ZC_EXP expf
#define ZC_EPS FLT_EPSILON
#define ZC_C(x) x##f
#else
#define ZC_SQRT sqrt
#define ZC_SIN sin
#define ZC_COS cos
#define ZC_ATAN2 atan2
#define ZC_FABS fabs
#define ZC_FLOOR floor
#define ZC_LOG log
#define ZC_EXP exp
#define ZC_EPS DBL_EPSILON
#define ZC_C(x) x
#endif

/* isfinite is a C99 type-generic macro: fine for float and double. */
#define ZC_FINITE(v) (isfinite(v))

#endif
