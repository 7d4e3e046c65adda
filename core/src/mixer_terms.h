/* The inverse mixer's product w = A^-1 U (mixer.h osa_mixer_inverse) on a bare matrix: one
 * source for mixer.c and the batched OSA tick (osa_batch.c). Private to the core. */
#ifndef OSAMPC_MIXER_TERMS_H
#define OSAMPC_MIXER_TERMS_H

#include "osampc/real.h"

static inline void osa_mixer_inverse_of(const osa_real A_inv[4][4], const osa_real U[4],
                                        osa_real w_sq[4])
{
    int i, j;
    for (i = 0; i < 4; i++) {
        osa_real s = OSA_R(0.0);
        for (j = 0; j < 4; j++) s += A_inv[i][j] * U[j];
        w_sq[i] = s;
    }
}

#endif
