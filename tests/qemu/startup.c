/*
 * Bare-metal start-up and semihosting for the qemu Cortex-M test image: vector table,
 * reset handler (copies .data, clears .bss, enables the FPU), fault handlers that report
 * and exit, and the two semihosting calls the test needs (SYS_WRITE0, SYS_EXIT).
 */
#include <stdint.h>
#include "target.h"

extern uint32_t __stack_top, __data_load, __data_start, __data_end, __bss_start, __bss_end;
int main(void);
void reset_handler(void);
static void fault_handler(void);

/* ARM semihosting: operation in r0, argument in r1, trap with BKPT 0xAB (M-profile). */
static uint32_t semihost(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void target_write(const char *s)
{
    semihost(0x04, s); /* SYS_WRITE0 */
}

void target_exit(int status)
{
    /* SYS_EXIT with ADP_Stopped_ApplicationExit (qemu exits 0) or RunTimeErrorUnknown (1) */
    semihost(0x18, (const void *)(uintptr_t)(status == 0 ? 0x20026u : 0x20023u));
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static const void *const vectors[16] = {
    &__stack_top, (const void *)reset_handler, (const void *)fault_handler,
    (const void *)fault_handler, (const void *)fault_handler, (const void *)fault_handler,
    (const void *)fault_handler, 0, 0, 0, 0, (const void *)fault_handler,
    (const void *)fault_handler, 0, (const void *)fault_handler, (const void *)fault_handler,
};

static void fault_handler(void)
{
    target_write("qemu-test: FAULT (exception taken)\n");
    target_exit(1);
}

void reset_handler(void)
{
    uint32_t *src = &__data_load, *dst = &__data_start;
    volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
    while (dst < &__data_end)
        *dst++ = *src++;
    for (dst = &__bss_start; dst < &__bss_end;)
        *dst++ = 0;
    *cpacr |= 0xFu << 20; /* CP10, CP11 full access: the FPU */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    target_exit(main());
}
