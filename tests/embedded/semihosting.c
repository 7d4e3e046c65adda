#include <stdint.h>
#include "semihosting.h"

#define SYS_WRITE0                   0x04
#define SYS_EXIT                     0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026 /* QEMU exits with status 0 */
#define ADP_STOPPED_RUNTIME_ERROR    0x20023 /* QEMU exits with status 1 */

static int semihost_call(int op, uintptr_t arg)
{
    register int r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihost_write(const char *s) { (void)semihost_call(SYS_WRITE0, (uintptr_t)s); }

void semihost_write_uint(unsigned long x)
{
    char buf[24];
    int i = (int)sizeof buf - 1;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + x % 10u);
        x /= 10u;
    } while (x != 0u);
    semihost_write(&buf[i]);
}

void semihost_exit(int code)
{
    /* 32-bit SYS_EXIT takes the reason itself in r1, not a parameter block. */
    (void)semihost_call(SYS_EXIT,
                        code == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR);
    for (;;) {}
}
