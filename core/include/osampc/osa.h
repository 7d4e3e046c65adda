/* The OSA cascade (model.md §2): one-step-ahead predictive control of a
 * quadrotor, altitude -> position -> attitude within one tick.
 *
 * Flight-controller module style: the caller owns every struct;
 *   osa_params_default(&p);  ...adjust p...;  osa_init(&c, &p);
 *   osa_reset(&c, pos0, yaw0);               (reference filters at rest there)
 *   each tick: status = osa_update(&c, &meas, &setpoint, dt, &out);
 * No allocation, no globals, no I/O. Whatever it is fed, out.U is finite and
 * inside [U_min, U_max] (box mode) or needs only rotor speeds inside
 * [omega_min, omega_max] (rotor mode), and the returned status says what
 * happened. */
#ifndef OSAMPC_OSA_H
#define OSAMPC_OSA_H

#include "osampc/real.h"
#include "osampc/vehicle.h"
#include "osampc/mixer.h"
#include "osampc/model.h"
#include "osampc/ref_filter.h"

/* Index of the channels of sub-system Pi1 (Z1 = (z, phi, theta, psi)). */
enum { OSA_Z = 0, OSA_PHI = 1, OSA_THETA = 2, OSA_PSI = 3 };
/* Index of the extended error e_bar = (e_z0, e_z, e_phi, e_theta, e_psi), model.md §2e. */
enum { OSA_EBAR_ZI = 0, OSA_EBAR_Z = 1, OSA_EBAR_PHI = 2, OSA_EBAR_THETA = 3, OSA_EBAR_PSI = 4 };

typedef enum {
    OSA_CONSTRAINTS_BOX = 0,  /* U_min <= U <= U_max (the paper's eq. 22) */
    OSA_CONSTRAINTS_ROTOR = 1 /* omega_min^2 <= w_i <= omega_max^2 with U = A w */
} osa_constraint_mode;

/* How rotor mode chooses U when U_free needs rotor speeds outside the box
 * (model.md §2e). */
typedef enum {
    OSA_ALLOC_WEIGHTED = 0,       /* the QP (2e.6): every axis traded by the weights H */
    OSA_ALLOC_PRIORITIZED = 1,    /* lexicographic: thrust, then roll and pitch, then yaw */
    OSA_ALLOC_ATTITUDE_FIRST = 2, /* lexicographic: roll and pitch, then thrust, then yaw */
    OSA_ALLOC_SHARED = 3          /* attitude_share of the roll/pitch demand (and yaw_share of the
                                     yaw demand), thrust, the rest of roll/pitch, yaw
                                     (osa_rotor_alloc_shared) */
} osa_allocation;

typedef struct {
    osa_vehicle model; /* the nominal model the controller believes in */

    /* Sub-system Pi1, model.md §2a/2b/2e. One prediction horizon per channel
     * (z, phi, theta, psi); the integral state e_z0 uses h[OSA_Z]. */
    osa_real h[4];           /* [s] */
    osa_real Qbar[5][5];     /* weight on e_bar(t+h), symmetric >= 0. Law 2a: Qbar[1][1] = q_z;
                                law 2b: Qbar[0][0] = q_z and Qbar[1][1] = 0. */
    osa_real R[4][4];        /* weight on U, symmetric > 0 */
    int integral;            /* 1: integrate e_z into e_z0 (law 2b) */
    int anti_windup;         /* 1: conditional integration while U1 is saturated */
    osa_real integral_limit; /* |e_z0| <= integral_limit [m s] (a last-resort clamp) */

    /* Sub-system Pi2, model.md §2c. */
    osa_real h_pos;       /* [s] */
    osa_real Q_pos[2][2]; /* symmetric >= 0 */
    osa_real R_pos[2][2]; /* symmetric > 0 */
    osa_real max_tilt;    /* |V_i| <= sin(max_tilt) [rad], 0 < max_tilt < pi/2 */
    /* Altitude first (model.md §2c): 1 = the tilt is limited further, so that the
     * thrust bound still holds the vertical force the altitude rows ask for, but
     * |V| never below lateral_margin (in [0, 1], a sine). 0, the default (the paper):
     * max_tilt only. */
    int altitude_priority;
    osa_real lateral_margin;

    /* Reference filters, model.md §2d, for x, y, z, psi. */
    osa_real ref_zeta[4];
    osa_real ref_omega[4]; /* [rad/s]; <= 0 passes the setpoint through */

    /* Constraints, model.md §2e. */
    osa_constraint_mode constraints;
    osa_real U_min[4], U_max[4];   /* box mode: the bounds of U. Rotor mode: not used, the
                                      command is U = A w with every w_i in the rotor box */
    osa_real omega_min, omega_max; /* rotor speed limits [rad/s], used by OSA_CONSTRAINTS_ROTOR
                                      and to report rotor-limit violations in box mode */
    osa_allocation allocation;     /* rotor mode only (rotor_alloc.h); box mode ignores it */
    osa_real attitude_share;       /* OSA_ALLOC_SHARED: the share in [0, 1] of the roll/pitch
                                      demand served before the thrust (model.md §2e') */
    osa_real yaw_share;            /* OSA_ALLOC_SHARED: the share in [0, 1] of the yaw demand
                                      served before the thrust, after attitude_share's (model.md
                                      §2e', "A yaw share"); 0, the default: yaw last */

    /* Offset-free prediction (model.md §2h): 1 = the disturbance estimate of the
     * measurement (force_ext, torque_ext) enters the predicted dynamics f, and R
     * weighs U - U_ss, U_ss the command that holds the predicted equilibrium.
     * 0 (the paper) ignores both fields. */
    int offset_free;
} osa_params;

typedef struct {
    osa_real pos[3];        /* x, y, z, world frame ENU [m] */
    osa_real vel[3];        /* world frame [m/s] */
    osa_real euler[3];      /* phi, theta, psi [rad] */
    osa_real euler_rate[3]; /* d/dt of phi, theta, psi [rad/s] */
    /* The disturbance estimate (model.md §1c, the estimator), zero when none runs:
     * force_ext is the external force in world axes [N], the payload weight in it
     * (a 6 N payload hanging below: force_ext[2] = -6); torque_ext the unmodelled
     * torque on the phi, theta, psi channels [N m]. Zero is "nothing known", so a
     * controller that uses it flies the nominal model without an estimator. */
    osa_real force_ext[3];
    osa_real torque_ext[3];
} osa_measurement;

typedef struct {
    osa_real pos[3]; /* target position, input of the reference filters [m] */
    osa_real yaw;    /* target yaw [rad] */
} osa_setpoint;

/* Status bits returned by osa_update (0 = nominal). */
#define OSA_STATUS_NONFINITE_INPUT                                                                 \
    (1u << 0) /* measurement, setpoint or dt not finite: safe command */
#define OSA_STATUS_NUMERIC       (1u << 1) /* an intermediate value overflowed: safe command */
#define OSA_STATUS_SAT_U1        (1u << 2) /* U1 is at a bound (likewise U2..U4 below) */
#define OSA_STATUS_SAT_U2        (1u << 3)
#define OSA_STATUS_SAT_U3        (1u << 4)
#define OSA_STATUS_SAT_U4        (1u << 5)
#define OSA_STATUS_TILT_LIMITED  (1u << 6) /* position loop asked for more than max_tilt */
#define OSA_STATUS_NO_THRUST     (1u << 7) /* F <= 0: position loop gave level attitude */
#define OSA_STATUS_INTEGRAL_HELD (1u << 8) /* anti-windup froze e_z0 this tick */
#define OSA_STATUS_ATTITUDE_LIMIT                                                                  \
    (1u << 9) /* cos(phi)cos(theta) <= 0: altitude law has no authority */
#define OSA_STATUS_ROTOR_LIMITED                                                                   \
    (1u << 10) /* the command needs some w_i outside [omega_min^2, omega_max^2] */
#define OSA_STATUS_BAD_PARAMS (1u << 11) /* osa_init got invalid params: safe command only */
#define OSA_STATUS_DISTURBANCE_IGNORED                                                             \
    (1u << 12) /* offset_free: force_ext/torque_ext not finite or beyond OSA_DISTURBANCE_MAX_G:    \
                  flown as zero this tick */
/* The largest disturbance offset-free prediction believes: |force_ext_i| <= this times M g,
 * |torque_ext_i| <= this times M g l (10 g of acceleration; ours). */
#define OSA_DISTURBANCE_MAX_G OSA_R(10.0)

typedef struct {
    osa_real U[4];      /* applied command: U1 [N], U2, U3 [N], U4 [N m] */
    osa_real U_free[4]; /* the unconstrained OSA solution of this tick */
    osa_real omega[4];  /* rotor speeds of U through the inverse mixer, clamped to [omega_min,
                           omega_max] [rad/s] */
    osa_real ref_pos[3], ref_vel[3], ref_acc[3]; /* reference filter outputs used this tick */
    osa_real ref_euler[3]; /* phi_ref, theta_ref (from the position loop), psi_ref */
    osa_real e_z0;         /* altitude integral after this tick [m s] */
    unsigned status;
} osa_output;

typedef struct {
    osa_params p;
    osa_mixer mixer;
    osa_ref_filter ref[4];         /* x, y, z, psi */
    osa_real e_z0;                 /* integral of e_z [m s] */
    osa_real omega_last[4];        /* rotor speeds of the last command, for Omega_r in f */
    osa_real U_last[4];            /* last valid command, basis of the safe command */
    unsigned params_bad;           /* nonzero: osa_params_check failed at init */
    unsigned separable;            /* 1: valid params with separable weights (the paper's kind): the
                                      tick takes the clipping path that osa_update_batch runs too */
    osa_real sin_max_tilt;         /* sin(p.max_tilt), the tilt limit's (model.md §2c), at init */
    osa_model_quotients quotients; /* of p.model's f and G (model.h), at init */
} osa_controller;

/* The paper's gains and bounds (model.md §3), OS4 model, law 2b (integral on),
 * anti-windup on, box constraints at the paper's U_min/U_max. */
void osa_params_default(osa_params *p);
/* What osa_params_check found: OSA_PARAMS_OK, or the first field group that is
 * not usable (the binding reports a bad scenario by this name). */
typedef enum {
    OSA_PARAMS_OK = 0,
    OSA_PARAMS_BAD_MODEL = 1,          /* model: mass, inertia, alpha, beta, J_r, l, g */
    OSA_PARAMS_BAD_HORIZON = 2,        /* h */
    OSA_PARAMS_BAD_QBAR = 3,           /* Qbar: symmetric >= 0 */
    OSA_PARAMS_BAD_R = 4,              /* R: symmetric > 0 */
    OSA_PARAMS_BAD_INTEGRAL_LIMIT = 5, /* integral_limit */
    OSA_PARAMS_BAD_POSITION = 6,       /* h_pos, Q_pos, R_pos */
    OSA_PARAMS_BAD_MAX_TILT = 7,       /* max_tilt, altitude_priority, lateral_margin */
    OSA_PARAMS_BAD_REF_FILTER = 8,     /* ref_zeta, ref_omega */
    OSA_PARAMS_BAD_U_BOX = 9,          /* U_min, U_max */
    OSA_PARAMS_BAD_ROTOR_LIMITS = 10,  /* omega_min, omega_max */
    OSA_PARAMS_BAD_CONSTRAINTS = 11    /* constraints, allocation, attitude_share, yaw_share */
} osa_params_fault;

osa_params_fault osa_params_check(const osa_params *p);

void osa_init(osa_controller *c, const osa_params *p);
/* The set the command lives in: box mode [U_min, U_max]; rotor mode the
 * per-component range of U = A w over the rotor box (U_min/U_max are not
 * used there: the rotor box is the constraint set). After osa_init. */
void osa_command_box(const osa_controller *c, osa_real lo[4], osa_real hi[4]);
/* Integral to zero, reference filters at rest at pos / yaw, hover-level last command. */
void osa_reset(osa_controller *c, const osa_real pos[3], osa_real yaw);
/* One controller tick: reference filters are read at time t, then advanced by dt. Writes
 * every field of *out, the safe command's ticks too (tests/c/test_core_robust.c). */
unsigned osa_update(osa_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                    osa_real dt, osa_output *out);

#endif
