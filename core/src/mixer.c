/* The rotor table and everything derived from it (SPEC §1).
 *
 * For a rotor at r = l (x, y, 0) in the body frame with thrust f = alpha w^2
 * along +z, the torque r x F = l f (y, -x, 0). With roll torque = l U2 and
 * pitch torque = l U3 this gives the U2 row alpha*y and the U3 row -alpha*x.
 * A rotor spinning counter-clockwise seen from above (angular velocity +z)
 * feels a drag torque -beta w^2 about z, which the airframe takes: U4 row
 * -spin * beta. Omega_r counts counter-clockwise speeds positive. */
#include "osampc/mixer.h"

static const osa_rotor rotor_table[OSA_N_ROTORS] = {
    { OSA_R(1.0), OSA_R(0.0), +1 },  /* 1 front, CCW */
    { OSA_R(0.0), OSA_R(-1.0), -1 }, /* 2 right, CW  */
    { OSA_R(-1.0), OSA_R(0.0), +1 }, /* 3 back,  CCW */
    { OSA_R(0.0), OSA_R(1.0), -1 },  /* 4 left,  CW  */
};

const osa_rotor *osa_rotor_table(void) { return rotor_table; }

/* Gauss-Jordan with partial pivoting; A is the 4x4 mixer, well conditioned
 * once rows are scaled, so no more is needed. Returns 0 if singular. */
static int invert4(const osa_real A[4][4], osa_real out[4][4])
{
    osa_real m[4][8];
    int i, j, k;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            m[i][j] = A[i][j];
            m[i][j + 4] = (i == j) ? OSA_R(1.0) : OSA_R(0.0);
        }
    for (k = 0; k < 4; k++) {
        int piv = k;
        for (i = k + 1; i < 4; i++)
            if (osa_fabs(m[i][k]) > osa_fabs(m[piv][k])) piv = i;
        if (m[piv][k] == OSA_R(0.0)) return 0;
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
    return 1;
}

void osa_mixer_init(osa_mixer *mx, const osa_vehicle *v)
{
    int i, j;
    for (i = 0; i < OSA_N_ROTORS; i++) {
        const osa_rotor *r = &rotor_table[i];
        mx->A[0][i] = v->thrust_factor;
        mx->A[1][i] = v->thrust_factor * r->y;
        mx->A[2][i] = -v->thrust_factor * r->x;
        mx->A[3][i] = -(osa_real)r->spin * v->drag_factor;
    }
    if (!invert4(mx->A, mx->A_inv))
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) mx->A_inv[i][j] = OSA_R(0.0);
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
    int i, j;
    for (i = 0; i < 4; i++) {
        osa_real s = OSA_R(0.0);
        for (j = 0; j < 4; j++) s += mx->A_inv[i][j] * U[j];
        w_sq[i] = s;
    }
}

osa_real osa_mixer_net_rotor_speed(const osa_real omega[4])
{
    osa_real s = OSA_R(0.0);
    int i;
    for (i = 0; i < OSA_N_ROTORS; i++) s += (osa_real)rotor_table[i].spin * omega[i];
    return s;
}
