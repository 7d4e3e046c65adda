/* Instructions executed between two points, on QEMU with -icount shift=7.
 *
 * With -icount, QEMU's virtual clock advances exactly 2^shift ns per guest
 * instruction, and a device register read sees the clock of the instruction
 * that reads it. SysTick, clocked from the CPU clock of the netduinoplus2
 * machine (168 MHz), counts that virtual time: 2^7 ns * 168 MHz = 21.504
 * SysTick ticks per instruction, fine enough that rounding gives the exact
 * count. insn_counter_check() measures a block of known length (a run of
 * nops) and fails the test if the count is not exact. */
#ifndef OSAMPC_TEST_EMBEDDED_INSN_COUNTER_H
#define OSAMPC_TEST_EMBEDDED_INSN_COUNTER_H

#include <stdint.h>

#define INSN_ICOUNT_SHIFT 7          /* must match qemu_test.sh */
#define INSN_CPU_HZ       168000000u /* netduinoplus2 SYSCLK */

void insn_counter_start(void);
/* SysTick's current value (counts down); inline, so each read is one load. */
static inline uint32_t insn_counter_now(void) { return *(volatile uint32_t *)0xE000E018u; }
uint32_t insn_count(uint32_t start, uint32_t end); /* instructions from start to end */
/* 0 if a run of 1000 nops counts as exactly 1000 instructions. */
int insn_counter_check(void);

#endif
