/* The Crazyflie 2.1's physical constants, written once: the adapter
 * (osa_crazyflie.c) builds its OSA model from them, and the host flight test
 * (tests/crazyflie/) builds the simulated vehicle from them. No other include,
 * so that a double-precision simulator can read them too. */
#ifndef OSA_CRAZYFLIE21_H
#define OSA_CRAZYFLIE21_H

/* The Crazyflie 2.1 (brushed motors, stock propellers). Sources:
 *  mass: Bitcraze, Crazyflie 2.1 datasheet, take-off weight 27 g (Forster 2015: 0.027 kg)
 *  inertia: J. Forster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter",
 *           ETH Zurich 2015 (research-collection.ethz.ch/handle/20.500.11850/214143),
 *           diagonal of the identified tensor (off-diagonal terms <= 11 % are neglected)
 *  arm length (hub to centre): firmware platform_defaults_cf2.h ARM_LENGTH = 0.046 m
 *  thrust factor: 14.5 g at 2500 rad/s (Bitcraze blog "measuring propeller rpm part 3",
 *           as RotorPy's crazyflie_params.py reads it): 2.3e-8 N s^2
 *  torque / thrust: Forster 2015 (the firmware's THRUST2TORQUE = 0.005964552 m)
 *  THRUST_MAX: firmware platform_defaults_cf2.h, 0.12 N per motor: the force that the
 *           power distribution maps to full PWM, i.e. normalizedForces = 1
 *  rotor inertia: not identified publicly; 0 (the gyroscopic term of 2 g props is negligible)
 * scenarios/crazyflie-payload.toml states the same numbers (tests/python/test_crazyflie_vehicle.py
 * checks that they are equal). */
#define OSA_CF_MASS          0.027f        /* [kg] */
#define OSA_CF_IXX           1.6571710e-5f /* [kg m^2] */
#define OSA_CF_IYY           1.6655602e-5f
#define OSA_CF_IZZ           2.9261652e-5f
#define OSA_CF_ARM_LENGTH    0.046f       /* [m] */
#define OSA_CF_THRUST_FACTOR 2.3e-8f      /* alpha [N s^2] */
#define OSA_CF_THRUST2TORQUE 0.005964552f /* beta / alpha [m] */
#define OSA_CF_THRUST_MAX    0.12f        /* [N] per motor */
#define OSA_CF_ROTOR_INERTIA 0.0f         /* [kg m^2] */
#define OSA_CF_GRAVITY       9.81f        /* [m/s^2] */

#endif
