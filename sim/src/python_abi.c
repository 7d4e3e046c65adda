/* Layout facts for the Python binding (src/osampc/_native.py).
 *
 * The binding mirrors the C structs with ctypes. A mirror that drifts from
 * the headers would silently corrupt memory, so at load time the binding
 * compares its own sizeof/offsetof against the table below and refuses to
 * load on any mismatch. Everything here is compile-time constants: no state,
 * no I/O. */
#include <stddef.h>
#include "osampc/osa.h"
#include "osampc/sim.h"
#include "osampc/pid.h"
#include "osampc/se3.h"
#include "osampc/lqr.h"

typedef struct {
    const char *type_name;  /* C type, e.g. "osa_params" */
    const char *field;      /* member name, or "" for the whole struct */
    size_t offset;          /* offsetof(type, field); 0 for the whole struct */
    size_t size;            /* sizeof(member) or sizeof(type) */
} osa_abi_entry;

#define ABI_TYPE(T) { #T, "", 0, sizeof(T) }
#define ABI_FIELD(T, F) { #T, #F, offsetof(T, F), sizeof(((T *)0)->F) }

static const osa_abi_entry abi_table[] = {
    ABI_TYPE(osa_rotor),
    ABI_FIELD(osa_rotor, x),
    ABI_FIELD(osa_rotor, y),
    ABI_FIELD(osa_rotor, spin),

    ABI_TYPE(osa_vehicle),
    ABI_FIELD(osa_vehicle, mass),
    ABI_FIELD(osa_vehicle, inertia),
    ABI_FIELD(osa_vehicle, thrust_factor),
    ABI_FIELD(osa_vehicle, drag_factor),
    ABI_FIELD(osa_vehicle, rotor_inertia),
    ABI_FIELD(osa_vehicle, arm_length),
    ABI_FIELD(osa_vehicle, gravity),
    ABI_FIELD(osa_vehicle, rotor),

    ABI_TYPE(osa_mixer),
    ABI_FIELD(osa_mixer, A),
    ABI_FIELD(osa_mixer, A_inv),

    ABI_TYPE(osa_ref_filter),
    ABI_FIELD(osa_ref_filter, zeta),
    ABI_FIELD(osa_ref_filter, omega),
    ABI_FIELD(osa_ref_filter, value),
    ABI_FIELD(osa_ref_filter, rate),

    ABI_TYPE(osa_params),
    ABI_FIELD(osa_params, model),
    ABI_FIELD(osa_params, h),
    ABI_FIELD(osa_params, Qbar),
    ABI_FIELD(osa_params, R),
    ABI_FIELD(osa_params, integral),
    ABI_FIELD(osa_params, anti_windup),
    ABI_FIELD(osa_params, integral_limit),
    ABI_FIELD(osa_params, h_pos),
    ABI_FIELD(osa_params, Q_pos),
    ABI_FIELD(osa_params, R_pos),
    ABI_FIELD(osa_params, max_tilt),
    ABI_FIELD(osa_params, ref_zeta),
    ABI_FIELD(osa_params, ref_omega),
    ABI_FIELD(osa_params, constraints),
    ABI_FIELD(osa_params, U_min),
    ABI_FIELD(osa_params, U_max),
    ABI_FIELD(osa_params, omega_min),
    ABI_FIELD(osa_params, omega_max),

    ABI_TYPE(osa_measurement),
    ABI_FIELD(osa_measurement, pos),
    ABI_FIELD(osa_measurement, vel),
    ABI_FIELD(osa_measurement, euler),
    ABI_FIELD(osa_measurement, euler_rate),

    ABI_TYPE(osa_setpoint),
    ABI_FIELD(osa_setpoint, pos),
    ABI_FIELD(osa_setpoint, yaw),

    ABI_TYPE(osa_output),
    ABI_FIELD(osa_output, U),
    ABI_FIELD(osa_output, U_free),
    ABI_FIELD(osa_output, omega),
    ABI_FIELD(osa_output, ref_pos),
    ABI_FIELD(osa_output, ref_vel),
    ABI_FIELD(osa_output, ref_acc),
    ABI_FIELD(osa_output, ref_euler),
    ABI_FIELD(osa_output, e_z0),
    ABI_FIELD(osa_output, status),

    ABI_TYPE(osa_controller),
    ABI_FIELD(osa_controller, p),
    ABI_FIELD(osa_controller, mixer),
    ABI_FIELD(osa_controller, ref),
    ABI_FIELD(osa_controller, e_z0),
    ABI_FIELD(osa_controller, omega_last),
    ABI_FIELD(osa_controller, U_last),
    ABI_FIELD(osa_controller, params_bad),

    ABI_TYPE(osa_sim_vehicle),
    ABI_FIELD(osa_sim_vehicle, mass),
    ABI_FIELD(osa_sim_vehicle, inertia),
    ABI_FIELD(osa_sim_vehicle, thrust_factor),
    ABI_FIELD(osa_sim_vehicle, drag_factor),
    ABI_FIELD(osa_sim_vehicle, rotor_inertia),
    ABI_FIELD(osa_sim_vehicle, arm_length),
    ABI_FIELD(osa_sim_vehicle, gravity),
    ABI_FIELD(osa_sim_vehicle, wind_arm),
    ABI_FIELD(osa_sim_vehicle, payload_arm),
    ABI_FIELD(osa_sim_vehicle, motor_tau),
    ABI_FIELD(osa_sim_vehicle, omega_min),
    ABI_FIELD(osa_sim_vehicle, omega_max),
    ABI_FIELD(osa_sim_vehicle, payload_kind),
    ABI_FIELD(osa_sim_vehicle, payload),
    ABI_FIELD(osa_sim_vehicle, payload_release_time),
    ABI_FIELD(osa_sim_vehicle, wind_scale),
    ABI_FIELD(osa_sim_vehicle, initial_pos),
    ABI_FIELD(osa_sim_vehicle, initial_yaw),
    ABI_FIELD(osa_sim_vehicle, rotor),

    ABI_TYPE(osa_sim_wind_params),
    ABI_FIELD(osa_sim_wind_params, gust_amplitude),
    ABI_FIELD(osa_sim_wind_params, gust_start),
    ABI_FIELD(osa_sim_wind_params, gust_duration),
    ABI_FIELD(osa_sim_wind_params, turb_tau),
    ABI_FIELD(osa_sim_wind_params, turb_sigma),

    ABI_TYPE(osa_sim_config),
    ABI_FIELD(osa_sim_config, plant),
    ABI_FIELD(osa_sim_config, ground),
    ABI_FIELD(osa_sim_config, dt_plant),
    ABI_FIELD(osa_sim_config, plant_steps_per_tick),
    ABI_FIELD(osa_sim_config, wind),
    ABI_FIELD(osa_sim_config, noise_sigma),
    ABI_FIELD(osa_sim_config, n_setpoints),
    ABI_FIELD(osa_sim_config, setpoint_time),
    ABI_FIELD(osa_sim_config, setpoint_value),
    ABI_FIELD(osa_sim_config, wind_params),

    ABI_TYPE(osa_run_metrics_settings),
    ABI_FIELD(osa_run_metrics_settings, U_min),
    ABI_FIELD(osa_run_metrics_settings, U_max),
    ABI_FIELD(osa_run_metrics_settings, recovery_window),
    ABI_FIELD(osa_run_metrics_settings, recovery_band),
    ABI_FIELD(osa_run_metrics_settings, rotor_tolerance),
    ABI_FIELD(osa_run_metrics_settings, takeoff_height),

    ABI_TYPE(osa_sim),
    ABI_FIELD(osa_sim, cfg),
    ABI_FIELD(osa_sim, n),
    ABI_FIELD(osa_sim, t),
    ABI_FIELD(osa_sim, tick),
    ABI_FIELD(osa_sim, veh),
    ABI_FIELD(osa_sim, ctrl),
    ABI_FIELD(osa_sim, state),
    ABI_FIELD(osa_sim, u_hold),
    ABI_FIELD(osa_sim, rng),
    ABI_FIELD(osa_sim, control),
    ABI_FIELD(osa_sim, control_ctx),
    ABI_FIELD(osa_sim, seed),
    ABI_FIELD(osa_sim, wind_state),
    ABI_FIELD(osa_sim, wind_rng),
    ABI_FIELD(osa_sim, metrics),
    ABI_FIELD(osa_sim, faults),

    ABI_TYPE(osa_pid_params),
    ABI_FIELD(osa_pid_params, model),
    ABI_FIELD(osa_pid_params, pos_kp),
    ABI_FIELD(osa_pid_params, pos_kd),
    ABI_FIELD(osa_pid_params, pos_ki),
    ABI_FIELD(osa_pid_params, alt_kp),
    ABI_FIELD(osa_pid_params, alt_kd),
    ABI_FIELD(osa_pid_params, alt_ki),
    ABI_FIELD(osa_pid_params, att_kp),
    ABI_FIELD(osa_pid_params, att_kd),
    ABI_FIELD(osa_pid_params, att_ki),
    ABI_FIELD(osa_pid_params, pos_i_limit),
    ABI_FIELD(osa_pid_params, alt_i_limit),
    ABI_FIELD(osa_pid_params, att_i_limit),
    ABI_FIELD(osa_pid_params, max_tilt),
    ABI_FIELD(osa_pid_params, ref_zeta),
    ABI_FIELD(osa_pid_params, ref_omega),
    ABI_FIELD(osa_pid_params, U_min),
    ABI_FIELD(osa_pid_params, U_max),

    ABI_TYPE(osa_pid_controller),
    ABI_FIELD(osa_pid_controller, p),
    ABI_FIELD(osa_pid_controller, ref),
    ABI_FIELD(osa_pid_controller, i_pos),
    ABI_FIELD(osa_pid_controller, i_z),
    ABI_FIELD(osa_pid_controller, i_att),
    ABI_FIELD(osa_pid_controller, U_last),
    ABI_FIELD(osa_pid_controller, params_bad),

    ABI_TYPE(osa_se3_params),
    ABI_FIELD(osa_se3_params, model),
    ABI_FIELD(osa_se3_params, kx),
    ABI_FIELD(osa_se3_params, kv),
    ABI_FIELD(osa_se3_params, ki),
    ABI_FIELD(osa_se3_params, i_limit),
    ABI_FIELD(osa_se3_params, kR),
    ABI_FIELD(osa_se3_params, kW),
    ABI_FIELD(osa_se3_params, max_tilt),
    ABI_FIELD(osa_se3_params, ref_zeta),
    ABI_FIELD(osa_se3_params, ref_omega),
    ABI_FIELD(osa_se3_params, U_min),
    ABI_FIELD(osa_se3_params, U_max),

    ABI_TYPE(osa_se3_controller),
    ABI_FIELD(osa_se3_controller, p),
    ABI_FIELD(osa_se3_controller, ref),
    ABI_FIELD(osa_se3_controller, i_pos),
    ABI_FIELD(osa_se3_controller, U_last),
    ABI_FIELD(osa_se3_controller, params_bad),

    ABI_TYPE(osa_lqr_params),
    ABI_FIELD(osa_lqr_params, model),
    ABI_FIELD(osa_lqr_params, K),
    ABI_FIELD(osa_lqr_params, U_hover),
    ABI_FIELD(osa_lqr_params, anti_windup),
    ABI_FIELD(osa_lqr_params, i_limit),
    ABI_FIELD(osa_lqr_params, ref_zeta),
    ABI_FIELD(osa_lqr_params, ref_omega),
    ABI_FIELD(osa_lqr_params, U_min),
    ABI_FIELD(osa_lqr_params, U_max),

    ABI_TYPE(osa_lqr_controller),
    ABI_FIELD(osa_lqr_controller, p),
    ABI_FIELD(osa_lqr_controller, ref),
    ABI_FIELD(osa_lqr_controller, e_zi),
    ABI_FIELD(osa_lqr_controller, U_last),
    ABI_FIELD(osa_lqr_controller, params_bad),
};

/* Bumped when the meaning of this table changes (not when a struct does:
 * the table itself catches that). */
int osa_abi_version(void) { return 1; }

/* The layout table and its length. */
const osa_abi_entry *osa_abi_table(size_t *count)
{
    if (count) *count = sizeof abi_table / sizeof abi_table[0];
    return abi_table;
}

/* sizeof(osa_real): 4 = float core (OSA_SINGLE), 8 = double core. */
int osa_abi_real_size(void) { return (int)sizeof(osa_real); }
/* sizeof of an enum as the compiler lays it out (the mirrors use it for every enum field). */
int osa_abi_enum_size(void) { return (int)sizeof(osa_plant_kind); }
int osa_abi_sim_nstate(void) { return OSA_SIM_NSTATE; }
int osa_abi_log_ncols(void) { return OSA_L_NCOLS; }
int osa_abi_run_metrics_count(void) { return OSA_RM_COUNT; }
