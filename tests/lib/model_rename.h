/*
 * Compiles lib's model.c a second time inside a test, with every public name prefixed by
 * MODEL_PREFIX (e.g. zcf_), next to the library linked as usual. Usage:
 *   #define MODEL_PREFIX zcf_
 *   (configuration macros, e.g. ZC_REAL_FLOAT)
 *   #include "model_rename.h"   -- includes model.c under the new names
 *   #include "model_rename_end.h"
 *   #include "zoomcal/model.h"  -- the library's own declarations
 * Not a header in the usual sense: include it once per test translation unit.
 */
#define MODEL_CAT2(a, b) a##b
#define MODEL_CAT(a, b) MODEL_CAT2(a, b)
#define MODEL_RENAME(name) MODEL_CAT(MODEL_PREFIX, name)
#define zc_real MODEL_RENAME(real)
#define zc_intrinsics MODEL_RENAME(intrinsics)
#define zc_pose MODEL_RENAME(pose)
#define zc_intrinsics_check MODEL_RENAME(intrinsics_check)
#define zc_rotation MODEL_RENAME(rotation)
#define zc_rotation_angles MODEL_RENAME(rotation_angles)
#define zc_distortion MODEL_RENAME(distortion)
#define zc_undistort_point MODEL_RENAME(undistort_point)
#define zc_distort_point MODEL_RENAME(distort_point)
#define zc_world_to_camera MODEL_RENAME(world_to_camera)
#define zc_project_ideal MODEL_RENAME(project_ideal)
#define zc_project MODEL_RENAME(project)
#define zc_undistort_points MODEL_RENAME(undistort_points)
#define zc_distort_points MODEL_RENAME(distort_points)
#define zc_project_points MODEL_RENAME(project_points)
#include "model.c"
