/*
 * test_remap_dispatch's checks against remap.c built as for 32-bit ARM (ZC_ONE_SAMPLER: one
 * plain loop for runs inside the image, both formats, instead of inside_u8 for 8-bit ones):
 * the same output bit for bit as the library here, so the Cortex-M build's sampler is also
 * checked on the host, not only by qemu-test's vectors.
 */
#define ZC_ONE_SAMPLER 1
#include "test_remap_dispatch.c"
