/* The simulator's vector path works on blocks of OSA_SIM_LANES vehicles (docs/design.md,
 * "The simulator's vector path"): the plant kernels, the noise draws and the run metrics. */
#ifndef OSAMPC_SIM_LANES_H
#define OSAMPC_SIM_LANES_H

/* Lanes of a block: 8 doubles fill an AVX-512 register (two AVX2 ones). A batch is cut into
 * blocks; the last one may be short (a lane computes the same bits either way). */
#define OSA_SIM_LANES 8

#endif
