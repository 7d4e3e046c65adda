/* The mixer and everything else derived from the rotor table (model.md §1);
 * the derivation is in mixer.h. */
#include "osampc/mixer.h"
#include "mixer_terms.h"

void osa_mixer_unit_rows(const osa_rotor rotor[OSA_N_ROTORS], osa_real arm_length, osa_real N[4][4])
{
    int i;
    for (i = 0; i < OSA_N_ROTORS; i++) {
        N[0][i] = OSA_R(1.0);
        N[1][i] = rotor[i].y / arm_length;
        N[2][i] = -(rotor[i].x / arm_length);
        N[3][i] = -(osa_real)rotor[i].spin;
    }
}

/* The mixers are 4x4 with O(1) entries once the coefficients are divided
 * out, so partial pivoting is all the care they need. */
osa_real osa_mixer_invert(const osa_real M[4][4], osa_real out[4][4])
{
    osa_real m[4][8], min_pivot = OSA_REAL_MAX;
    int i, j, k;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            m[i][j] = M[i][j];
            m[i][j + 4] = (i == j) ? OSA_R(1.0) : OSA_R(0.0);
        }
    for (k = 0; k < 4; k++) {
        int piv = k;
        for (i = k + 1; i < 4; i++)
            if (osa_fabs(m[i][k]) > osa_fabs(m[piv][k])) piv = i;
        if (!(m[piv][k] != OSA_R(0.0))) { /* singular (or NaN) */
            for (i = 0; i < 4; i++)
                for (j = 0; j < 4; j++) out[i][j] = OSA_R(0.0);
            return OSA_R(0.0);
        }
        if (osa_fabs(m[piv][k]) < min_pivot) min_pivot = osa_fabs(m[piv][k]);
        if (piv != k)
            for (j = 0; j < 8; j++) {
                osa_real t = m[k][j];
                m[k][j] = m[piv][j];
                m[piv][j] = t;
            }
        {
            osa_real inv = OSA_R(1.0) / m[k][k];
            for (j = 0; j < 8; j++) m[k][j] *= inv;
        }
        for (i = 0; i < 4; i++) {
            osa_real f;
            if (i == k) continue;
            f = m[i][k];
            for (j = 0; j < 8; j++) m[i][j] -= f * m[k][j];
        }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) out[i][j] = m[i][j + 4];
    return min_pivot;
}

void osa_mixer_init(osa_mixer *mx, const osa_vehicle *v)
{
    const osa_real coef[4] = { v->thrust_factor, v->thrust_factor, v->thrust_factor,
                               v->drag_factor };
    osa_real N[4][4];
    int i, k;
    osa_mixer_unit_rows(v->rotor, v->arm_length, N);
    for (k = 0; k < 4; k++)
        for (i = 0; i < OSA_N_ROTORS; i++) mx->A[k][i] = coef[k] * N[k][i];
    osa_mixer_invert(mx->A, mx->A_inv);
}

void osa_mixer_forward(const osa_mixer *mx, const osa_real w_sq[4], osa_real U[4])
{
    int i, j;
    for (i = 0; i < 4; i++) {
        osa_real s = OSA_R(0.0);
        for (j = 0; j < 4; j++) s += mx->A[i][j] * w_sq[j];
        U[i] = s;
    }
}

void osa_mixer_inverse(const osa_mixer *mx, const osa_real U[4], osa_real w_sq[4])
{
    osa_mixer_inverse_of(mx->A_inv, U, w_sq);
}

osa_real osa_mixer_net_rotor_speed(const osa_rotor rotor[OSA_N_ROTORS], const osa_real omega[4])
{
    osa_real s = OSA_R(0.0);
    int i;
    for (i = 0; i < OSA_N_ROTORS; i++) s += (osa_real)rotor[i].spin * omega[i];
    return s;
}
