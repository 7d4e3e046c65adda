/* libFuzzer harness: the prioritized rotor allocation (model.md §2e,
 * rotor_alloc.h) in its three orders: thrust first, attitude first, shared.
 *
 * Input: a header byte (order = byte % 3, layout plus or X = (byte / 3) % 2),
 * then the vehicle (alpha, beta around the OS4's), the roll/pitch weights
 * (H[1][1], H[2][2] around 1, a coupling around 0; the rest of H around the
 * paper's), the demand Uf (around hover: m g, 0, 0, 0, scaled to the
 * vehicle's thrust factor), omega_min, omega_max (around 0 and 309.6), the
 * share sigma (around 0.5) and, where the input goes on, the yaw share rho
 * (around 0.5; an input that ends before it has none, rho = 0, as before rho).
 * Asserts, for every input: the work is within its bound
 * (OSA_ALLOC_MAX_WORK, OSA_ALLOC_MAX_WORK_SHARED) and the rows within
 * OSA_ALLOC_MAX_ROWS. When it returns 1 with omega_min <= omega_max: U and w
 * finite, w inside [omega_min^2, omega_max^2] exactly, and U = Uf where Uf
 * was feasible, else U = A w (the mixer forward of w, bit for bit). */
#include "fuzz_input.h"
#include "osampc/rotor_alloc.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    unsigned head = fuzz_byte(&in), order = head % 3u, layout = (head / 3u) % 2u;
    osa_vehicle v;
    osa_mixer mx;
    osa_alloc_info info;
    double H[4][4], Uf[4], U[4], w[4], Uw[4], omin, omax, wl, wh, sigma, rho, coupling;
    int i, j, ok, bound;

    osa_vehicle_default(&v);
    v.thrust_factor = fuzz_real(&in, v.thrust_factor);
    v.drag_factor = fuzz_real(&in, v.drag_factor);
    osa_rotor_layout(layout ? OSA_LAYOUT_X : OSA_LAYOUT_PLUS, v.arm_length, v.rotor);
    osa_mixer_init(&mx, &v);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) H[i][j] = 0.0;
    H[0][0] = fuzz_real(&in, 5e-2);
    H[1][1] = fuzz_real(&in, 1.0);
    H[2][2] = fuzz_real(&in, 1.0);
    H[3][3] = fuzz_real(&in, 1.0);
    coupling = fuzz_real(&in, 0.0);
    H[1][2] = H[2][1] = coupling;
    Uf[0] = fuzz_real(&in, v.mass * v.gravity);
    Uf[1] = fuzz_real(&in, 0.0);
    Uf[2] = fuzz_real(&in, 0.0);
    Uf[3] = fuzz_real(&in, 0.0);
    omin = fuzz_real(&in, 0.0);
    omax = fuzz_real(&in, 309.6);
    sigma = fuzz_real(&in, 0.5);
    rho = in.pos < in.size ? fuzz_real(&in, 0.5) : 0.0;
    wl = omin * omin;
    wh = omax * omax;

    if (order == 0) {
        ok = osa_rotor_alloc_prioritized(&mx, wl, wh, H, Uf, U, w, &info);
        bound = OSA_ALLOC_MAX_WORK;
    } else if (order == 1) {
        ok = osa_rotor_alloc_attitude_first(&mx, wl, wh, H, Uf, U, w, &info);
        bound = OSA_ALLOC_MAX_WORK;
    } else {
        ok = osa_rotor_alloc_shared(&mx, wl, wh, H, Uf, sigma, rho, U, w, &info);
        bound = OSA_ALLOC_MAX_WORK_SHARED;
    }
    FUZZ_ASSERT(info.work >= 0 && info.work <= bound, "order %u: work %d beyond its bound %d",
                order, info.work, bound);
    FUZZ_ASSERT(info.rows >= 0 && info.rows <= OSA_ALLOC_MAX_ROWS, "order %u: %d rows", order,
                info.rows);
    if (ok && wl <= wh) {
        for (i = 0; i < 4; i++) {
            FUZZ_ASSERT(isfinite(U[i]) && isfinite(w[i]), "order %u: U[%d] = %g, w[%d] = %g", order,
                        i, U[i], i, w[i]);
            FUZZ_ASSERT(w[i] >= wl && w[i] <= wh, "order %u: w[%d] = %.17g outside [%.17g, %.17g]",
                        order, i, w[i], wl, wh);
        }
        if (info.uf_feasible) { /* U = Uf, w = A^-1 Uf */
            for (i = 0; i < 4; i++)
                FUZZ_ASSERT(U[i] == Uf[i], "order %u: Uf feasible but U[%d] = %.17g != %.17g",
                            order, i, U[i], Uf[i]);
        } else { /* w clamped into the box, U = A w */
            osa_mixer_forward(&mx, w, Uw);
            for (i = 0; i < 4; i++)
                FUZZ_ASSERT(Uw[i] == U[i], "order %u: U[%d] = %.17g is not A w = %.17g", order, i,
                            U[i], Uw[i]);
        }
    }
    return 0;
}
