#include "insn_counter.h"

#define SYST_CSR  (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR  (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR  (*(volatile uint32_t *)0xE000E018u)
#define SYST_MASK 0x00FFFFFFu

/* SysTick ticks per instruction, times 1000: 2^shift ns * f_cpu. */
#define TICKS_PER_INSN_MILLI ((uint32_t)((1ull << INSN_ICOUNT_SHIFT) * INSN_CPU_HZ / 1000000ull))

static uint32_t overhead_ticks; /* what two back-to-back reads measure */

void insn_counter_start(void)
{
    uint32_t a, b;
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0;
    SYST_CSR = (1u << 2) | (1u << 0); /* processor clock, enabled, no interrupt */
    a = insn_counter_now();
    b = insn_counter_now();
    overhead_ticks = (a - b) & SYST_MASK;
}

uint32_t insn_count(uint32_t start, uint32_t end)
{
    uint32_t ticks = ((start - end) & SYST_MASK) - overhead_ticks;
    return (uint32_t)(((uint64_t)ticks * 1000u + TICKS_PER_INSN_MILLI / 2u) / TICKS_PER_INSN_MILLI);
}

int insn_counter_check(void)
{
    uint32_t a = insn_counter_now(), b;
    __asm__ volatile(".rept 1000\n\tnop\n\t.endr" ::: "memory");
    b = insn_counter_now();
    return insn_count(a, b) == 1000u ? 0 : 1;
}
