/* Services of the qemu test image's start-up code (startup.c). */
#ifndef ZOOMCAL_QEMU_TARGET_H
#define ZOOMCAL_QEMU_TARGET_H

void target_write(const char *s);       /* NUL-terminated text to the host's stdout */
void target_exit(int status) __attribute__((noreturn)); /* 0: qemu exits 0, else 1 */

#endif
