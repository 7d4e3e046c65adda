# Baseline controllers of issue 5 (C99, osa_real, no allocation): cascaded PID
# with anti-windup, the geometric SE(3) controller and the LQR state feedback
# about hover. They share the core's types (osa_measurement, osa_setpoint,
# osa_output), its reference filters and its vehicle model, and plug into the
# simulator as osa_sim_control_fn.
add_library(osampc_baselines STATIC
  src/pid.c
  src/se3.c
  src/lqr.c
)
target_include_directories(osampc_baselines PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(osampc_baselines PUBLIC osampc_core m)
