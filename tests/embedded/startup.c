/* Minimal Cortex-M4F start-up for the replay test: vector table, FPU on,
 * .data copied and .bss zeroed, main, then semihosting SYS_EXIT with its
 * result. A fault ends the run as a failure instead of hanging QEMU. */
#include <stdint.h>
#include "semihosting.h"

extern uint32_t _stack_top, _data_start, _data_end, _data_load, _bss_start, _bss_end;
int main(void);
void reset_handler(void);
static void start_c(void);
static void fault_handler(void);

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))&_stack_top,
    reset_handler,
    fault_handler,
    fault_handler,
    fault_handler,
    fault_handler,
    fault_handler, /* NMI..UsageFault */
    0,
    0,
    0,
    0,
    fault_handler,
    fault_handler,
    0,
    fault_handler,
    fault_handler, /* SVC..SysTick */
};

/* The FPU (CP10, CP11 in CPACR) must be on before the first float instruction,
 * so this runs in assembly and C starts after it. */
__attribute__((naked)) void reset_handler(void)
{
    __asm__ volatile("ldr r0, =0xE000ED88\n" /* CPACR */
                     "ldr r1, [r0]\n"
                     "orr r1, r1, #(0xF << 20)\n"
                     "str r1, [r0]\n"
                     "dsb\n"
                     "isb\n"
                     "b %c0\n" ::"i"(start_c));
}

static void start_c(void)
{
    uint32_t *src = &_data_load, *dst = &_data_start;
    while (dst < &_data_end) *dst++ = *src++;
    for (dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
    semihost_exit(main());
}

static void fault_handler(void)
{
    semihost_write("replay: FAILED, the M4F took a fault exception\n");
    semihost_exit(1);
}
