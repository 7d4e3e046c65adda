"""Scenario files: TOML, validated by pydantic v2 models (issue 2).

Every table is a model with extra="forbid" (an unknown key is an error) and
every number has its allowed range in Field(gt/ge/lt/le). load_scenario()
turns pydantic's errors into a ScenarioError whose lines name the field by
its dotted path (e.g. ``controller.altitude.h``) and the allowed range.

Defaults are the paper's (model.md §1 vehicle, model.md §3 gains and bounds), so a
scenario only has to state what it changes. They are read at import time from
the C core's osa_params_default / osa_vehicle_default (through the binding),
the one place they are written; the schema adds only what the core has no
field for (simulation, wind, noise, payload, the plant's extra parameters).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from . import _native as nat

# The C defaults: the paper's gains and bounds with the OS4 model (osa_params_default).
_C = nat.params_default()
_VEHICLE = _C.model


# The estimator's and the simulated sensors' defaults (estimator.h, sensing.h).
_EST = nat.new("osa_estimator_params")
nat.lib.osa_estimator_params_default(_EST)
_SENSING = nat.new("osa_sim_sensing_params")
nat.lib.osa_sim_sensing_params_default(_SENSING)


def _diag(matrix, first: int, n: int) -> tuple[float, ...]:
    return tuple(float(matrix[first + k][first + k]) for k in range(n))

Real = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Weight = Annotated[float, Field(ge=0, le=1e12, allow_inf_nan=False)]
PositiveWeight = Annotated[float, Field(gt=0, le=1e12, allow_inf_nan=False)]
Coordinate = Annotated[float, Field(ge=-1e6, le=1e6, allow_inf_nan=False)]
ForcePrior = Annotated[float, Field(gt=0, le=1e6)]  # an estimator's initial force std [N]


# A run whose in-memory log (n_ticks x LOG_NCOLS doubles per vehicle) exceeds this is
# warned about (Scenario.warnings); simulate() refuses only above its own LOG_BYTES_LIMIT.
LOG_WARN_BYTES = 2**30
# Plant steps in a controller period or a sensor period: far beyond any simulation one would
# run (10^6 steps of a tick), and a bound that keeps the step counts finite integers of C.
MAX_STEPS_PER_PERIOD = 10**6


class ScenarioError(ValueError):
    """A scenario file that cannot be used; str() lists every problem, one a line."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = problems
        super().__init__(f"{source}: invalid scenario\n" + "\n".join(f"  {p}" for p in problems))


def _is_tuple_field(annotation) -> bool:
    if getattr(annotation, "__origin__", None) is tuple or annotation is tuple:
        return True
    return any(_is_tuple_field(a) for a in getattr(annotation, "__args__", ()) or ())


class _Table(BaseModel):
    # strict: nothing is coerced ("0.65" is not a number, 1 and "yes" are not bools, "7" is not
    # a seed); pydantic's strict mode still takes an int where a float is expected (TOML 1).
    # No float field takes TOML's nan or inf: "must be finite" (_format_errors), checked before
    # the field's range.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _toml_array_to_tuple(cls, value, info):
        """TOML arrays are lists; strict mode takes only tuples for the fixed-length fields."""
        if isinstance(value, list) and _is_tuple_field(cls.model_fields[info.field_name].annotation):
            return tuple(value)
        return value


class Simulation(_Table):
    plant: Literal["paper", "rigid"] = "paper"
    duration: Annotated[float, Field(gt=0, le=1e5)] = 10.0
    # model.md §1b: 10 ms for "paper" (as in the paper), 1 ms for "rigid"; None = that default.
    dt_plant: Annotated[float, Field(gt=0, le=1.0)] | None = None
    dt_control: Annotated[float, Field(gt=0, le=1.0)] = 0.01  # 100 Hz (model.md §1b)
    ground: bool = True
    seed: Annotated[int, Field(ge=0, le=2**64 - 1)] = 0

    @property
    def plant_dt(self) -> float:
        if self.dt_plant is not None:
            return self.dt_plant
        return 0.01 if self.plant == "paper" else 0.001

    @property
    def plant_steps_per_tick(self) -> int:
        return max(1, round(self.dt_control / self.plant_dt))

    @model_validator(mode="after")
    def _control_is_multiple_of_plant(self):
        ratio = self.dt_control / self.plant_dt
        if not ratio <= MAX_STEPS_PER_PERIOD:  # also inf: dt_plant subnormal
            raise ValueError(
                f"dt_plant = {self.plant_dt:g} s: dt_control / dt_plant = {ratio:g} plant steps "
                f"per controller tick, at most {MAX_STEPS_PER_PERIOD:,}")
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ValueError(
                f"dt_control ({self.dt_control}) must be a whole multiple of dt_plant "
                f"({self.plant_dt}): the command is held over whole plant steps"
            )
        return self


class VehicleModel(_Table):
    """What the controller believes ([model]); every field defaults to [vehicle]'s."""
    mass: Annotated[float, Field(gt=0, le=1e4)] | None = None
    inertia: tuple[Positive, Positive, Positive] | None = None
    thrust_factor: Positive | None = None
    drag_factor: Positive | None = None
    rotor_inertia: NonNegative | None = None
    arm_length: Positive | None = None
    gravity: Positive | None = None
    layout: Literal["plus", "x"] | None = None


class Vehicle(_Table):
    """The true plant (model.md §1 table; Bouabdallah's OS4)."""
    mass: Annotated[float, Field(gt=0, le=1e4)] = _VEHICLE.mass
    inertia: tuple[Positive, Positive, Positive] = tuple(_VEHICLE.inertia)
    thrust_factor: Positive = _VEHICLE.thrust_factor
    drag_factor: Positive = _VEHICLE.drag_factor
    rotor_inertia: NonNegative = _VEHICLE.rotor_inertia
    arm_length: Positive = _VEHICLE.arm_length
    gravity: Positive = _VEHICLE.gravity
    # Rotor layout (core/include/osampc/vehicle.h), every hub at arm_length from the centre:
    # "plus" the paper's OS4 (1 front, 2 right, 3 back, 4 left), "x" the Crazyflie's
    # (1 front-right, 2 back-right, 3 back-left, 4 front-left); 1 and 3 spin CCW in both.
    layout: Literal["plus", "x"] = "plus"
    wind_arm: NonNegative = 0.01       # epsilon: rho_F = (0, 0, -wind_arm)
    payload_arm: NonNegative = 0.0     # varepsilon: rho = (0, 0, -payload_arm)
    motor_tau: Annotated[float, Field(ge=0, le=10)] = 0.0   # rigid plant motor lag [s]
    # The paper's 3 N per rotor: omega_max = sqrt(3 N / alpha) (osa_params_default).
    omega_min: NonNegative = _C.omega_min
    omega_max: Annotated[float, Field(gt=0, le=1e5)] = _C.omega_max
    initial_position: tuple[Coordinate, Coordinate, Coordinate] = (0.0, 0.0, 0.0)
    initial_yaw: Annotated[float, Field(ge=-math.pi, le=math.pi)] = 0.0

    @model_validator(mode="after")
    def _omega_order(self):
        if self.omega_min >= self.omega_max:
            raise ValueError(f"omega_min ({self.omega_min}) must be < omega_max ({self.omega_max})")
        return self


class Payload(_Table):
    kind: Literal["weight", "mass"] = "weight"
    weight_N: Weight | None = None          # kind = "weight": L [N] (model.md §1a)
    mass_kg: PositiveWeight | None = None   # kind = "mass": attached mass (rigid plant, model.md §1b)
    release_time: NonNegative | None = None  # [s]; omitted = carried to the end
    delivery_tolerance: Annotated[float, Field(gt=0, le=100)] = 0.05  # [m], for summary.json

    @model_validator(mode="after")
    def _amount_matches_kind(self):
        if self.kind == "weight":
            if self.mass_kg is not None:
                raise ValueError("mass_kg is for kind = \"mass\"; a weight payload takes weight_N")
        else:
            if self.weight_N is not None:
                raise ValueError("weight_N is for kind = \"weight\"; a mass payload takes mass_kg")
            if self.mass_kg is None:
                raise ValueError("kind = \"mass\" needs mass_kg (> 0)")
        return self

    def weight(self, gravity: float) -> float:
        """Weight carried until release [N]."""
        if self.kind == "mass":
            return float(self.mass_kg) * gravity
        return float(self.weight_N or 0.0)


GustForce = Annotated[float, Field(ge=-1e3, le=1e3, allow_inf_nan=False)]
TurbSigma = Annotated[float, Field(ge=0, le=1e3, allow_inf_nan=False)]


class Wind(_Table):
    """Wind force on the vehicle, world frame [N], times ``scale``.

    model = "paper": the gusts of model.md §1c.
    model = "gust": 1 - cos gust F(t) = A/2 (1 - cos(2 pi (t - t0)/D)) on [t0, t0 + D]
        (A = gust_amplitude [N] per axis, t0 = gust_start [s], D = gust_duration [s]).
    model = "turbulence": per axis white noise through 1/(tau s + 1), stationary std
        turbulence_sigma [N] per axis, time constant turbulence_tau [s]; seeded from
        simulation.seed on a stream separate from the measurement noise.
    """
    model: Literal["none", "paper", "gust", "turbulence"] = "none"
    scale: Annotated[float, Field(ge=0, le=1e3)] = 1.0
    gust_amplitude: tuple[GustForce, GustForce, GustForce] | None = None
    gust_start: Annotated[float, Field(ge=0, le=1e5, allow_inf_nan=False)] | None = None
    gust_duration: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] | None = None
    turbulence_tau: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] | None = None
    turbulence_sigma: tuple[TurbSigma, TurbSigma, TurbSigma] | None = None

    @model_validator(mode="after")
    def _params_match_model(self):
        gust = ("gust_amplitude", "gust_start", "gust_duration")
        turb = ("turbulence_tau", "turbulence_sigma")
        own = {"gust": gust, "turbulence": turb}.get(self.model, ())
        for name in gust + turb:
            if name not in own and getattr(self, name) is not None:
                raise ValueError(f'{name} is for model = "{"gust" if name in gust else "turbulence"}"'
                                 f' (model is "{self.model}")')
        for name in own:
            if getattr(self, name) is None:
                raise ValueError(f'model = "{self.model}" needs {name}')
        return self


class Noise(_Table):
    """Measurement noise, model.md §1c: independent N(0, sigma^2) per signal and sample.

    Either ``variance`` or ``sigma`` for every signal, optionally overridden per
    group by ``position``, ``velocity``, ``angles``, ``rates`` (each a sigma)."""
    variance: Annotated[float, Field(ge=0, le=1e6)] | None = None
    sigma: Annotated[float, Field(ge=0, le=1e3)] | None = None
    position: Annotated[float, Field(ge=0, le=1e3)] | None = None
    velocity: Annotated[float, Field(ge=0, le=1e3)] | None = None
    angles: Annotated[float, Field(ge=0, le=1e3)] | None = None
    rates: Annotated[float, Field(ge=0, le=1e3)] | None = None

    @model_validator(mode="after")
    def _one_of_variance_sigma(self):
        if self.variance is not None and self.sigma is not None:
            raise ValueError("give either variance or sigma, not both")
        return self

    def sigmas(self) -> list[float]:
        """The 12 standard deviations of osa_sim_config.noise_sigma:
        pos(3), vel(3), euler(3), euler_rate(3)."""
        base = math.sqrt(self.variance) if self.variance is not None else (self.sigma or 0.0)
        groups = [self.position, self.velocity, self.angles, self.rates]
        out: list[float] = []
        for g in groups:
            out += [base if g is None else g] * 3
        return out


# Position sensor presets of the sensing model "imu+position": (rate [Hz], sigma [m],
# latency [s], yaw sigma [rad]) from osa_sim_sensing_position_preset (sim/src/sensing.c
# states the sources): mocap ~100 Hz, 1 mm, 10 ms; gnss 10 Hz, 1 m, 100 ms.
def _position_preset(name: str) -> tuple[float, float, float, float]:
    p = nat.new("osa_sim_sensing_params")
    nat.lib.osa_sim_sensing_position_preset(p, getattr(nat.lib, f"OSA_SIM_POSITION_{name.upper()}"))
    return (p.position_rate, p.position_sigma, p.position_latency, p.yaw_sigma)


POSITION_PRESETS = {name: _position_preset(name) for name in ("mocap", "gnss")}
PositiveRate = Annotated[float, Field(gt=0, le=1e5, allow_inf_nan=False)]


class PositionSensor(_Table):
    """The position sensor of "imu+position" (yaw from the same sensor): a preset, and
    any of its numbers overridden."""
    preset: Literal["mocap", "gnss"] = "mocap"
    rate: PositiveRate | None = None                                            # [Hz]
    sigma: Annotated[float, Field(gt=0, le=1e3, allow_inf_nan=False)] | None = None  # [m]
    latency: Annotated[float, Field(ge=0, le=1.0, allow_inf_nan=False)] | None = None  # [s]
    yaw_sigma: Annotated[float, Field(gt=0, le=math.pi, allow_inf_nan=False)] | None = None

    def values(self) -> tuple[float, float, float, float]:
        """(rate, sigma, latency, yaw_sigma): the preset's, overridden where given."""
        preset = POSITION_PRESETS[self.preset]
        given = (self.rate, self.sigma, self.latency, self.yaw_sigma)
        return tuple(float(p if g is None else g) for p, g in zip(preset, given))


class Sensing(_Table):
    """What the controller's measurement comes from (model.md §1c).

    model = "paper": the true outputs plus the white noise of [noise], every tick.
    model = "imu+position": gyroscope and accelerometer at imu_rate (white noise density
        and bias random walk; defaults the attitude filter's, an MPU-6000), and the
        [sensing.position] sensor."""
    model: Literal["paper", "imu+position"] = "paper"
    imu_rate: PositiveRate = _SENSING.imu_rate
    gyro_noise_density: NonNegative = _SENSING.gyro_noise_density     # [rad/s/sqrt(Hz)]
    gyro_bias_walk: NonNegative = _SENSING.gyro_bias_walk             # [rad/s^2/sqrt(Hz)]
    accel_noise_density: NonNegative = _SENSING.accel_noise_density   # [m/s^2/sqrt(Hz)]
    accel_bias_walk: NonNegative = _SENSING.accel_bias_walk           # [m/s^3/sqrt(Hz)]
    position: PositionSensor = PositionSensor()

    @model_validator(mode="after")
    def _imu_fields_need_imu(self):
        """An IMU or position number changed under "paper" would be ignored: an error. The
        defaults may be written (a scenario dumped and loaded again)."""
        if self.model == "paper":
            for name in sorted(self.model_fields_set - {"model"}):
                if getattr(self, name) != type(self).model_fields[name].default:
                    raise ValueError(f'{name} is for model = "imu+position" (model is "paper": '
                                     "the paper's sensing takes its noise from [noise])")
        return self


class Estimator(_Table):
    """The estimator (model.md §5) between the sensors and every controller; off by default.
    The tuning defaults are osa_estimator_params_default's; the sensor variances come from
    [noise] ("paper")."""
    enabled: bool = False
    q_accel_trans: Annotated[float, Field(ge=0, le=1e6)] = _EST.q_accel_trans  # [m^2/s^3]
    q_accel_rot: Annotated[float, Field(ge=0, le=1e6)] = _EST.q_accel_rot      # [rad^2/s^3]
    q_force: Annotated[float, Field(gt=0, le=1e6)] = _EST.q_force              # [N^2/s]
    q_torque: Annotated[float, Field(gt=0, le=1e6)] = _EST.q_torque            # [N^2 m^2/s]
    # x y z [N]: a payload hangs on z, only wind pushes x and y (model.md §5a)
    sigma0_force: tuple[ForcePrior, ForcePrior, ForcePrior] = tuple(_EST.sigma0_force)
    sigma0_torque: Annotated[float, Field(gt=0, le=1e6)] = _EST.sigma0_torque  # [N m]
    # Sensing "paper": the filter's sigma of a signal whose [noise] sigma is below this
    # (SI units of each signal); a noise-free signal is then trusted to 1 mm, 1 mm/s ...
    sigma_floor: Annotated[float, Field(gt=0, le=1.0)] = 1e-3


class Attitude(_Table):
    """Attitude OSA, model.md §2a; paper: h = 0.1, Q = 1e2 I, R = 1e-2 I."""
    h: Annotated[float, Field(gt=0, le=10)] = _C.h[nat.lib.OSA_PHI]
    Q: tuple[NonNegative, NonNegative, NonNegative] = _diag(_C.Qbar, nat.lib.OSA_EBAR_PHI, 3)
    R: tuple[Positive, Positive, Positive] = _diag(_C.R, nat.lib.OSA_PHI, 3)


class Altitude(_Table):
    """Altitude OSA, model.md §2a (integral = false) or §2b (integral = true)."""
    h: Annotated[float, Field(gt=0, le=10)] = _C.h[nat.lib.OSA_Z]
    # The C default is law 2b: q_z on the integral e_z0.
    q: NonNegative = _C.Qbar[nat.lib.OSA_EBAR_ZI][nat.lib.OSA_EBAR_ZI]
    r: Positive = _C.R[nat.lib.OSA_Z][nat.lib.OSA_Z]
    integral: bool = bool(_C.integral)
    anti_windup: bool = bool(_C.anti_windup)
    integral_limit: Annotated[float, Field(gt=0, le=1e9)] = _C.integral_limit  # |e_z0| [m s]


class Position(_Table):
    """Position OSA, model.md §2c; paper: h = 1, Q_p = 1e2 I, R_p = 1e-2 I."""
    h: Annotated[float, Field(gt=0, le=10)] = _C.h_pos
    Q: tuple[NonNegative, NonNegative] = _diag(_C.Q_pos, 0, 2)
    R: tuple[Positive, Positive] = _diag(_C.R_pos, 0, 2)
    # The paper gives none; the core's 35 deg keeps arcsin defined and the thrust useful.
    max_tilt: Annotated[float, Field(gt=0, lt=math.pi / 2)] = _C.max_tilt
    # Altitude first (model.md §2c): the tilt limited so that the thrust bound still holds
    # the vertical force, but never below lateral_margin (a sine). Off for the paper's OSA;
    # osa-flight always has it.
    altitude_priority: bool = bool(_C.altitude_priority)
    lateral_margin: Annotated[float, Field(ge=0, le=1)] = _C.lateral_margin


class Reference(_Table):
    """Second-order reference filters, model.md §2d. omega <= 0 is not allowed here
    (the C core would pass the step through; use a large omega for that)."""
    # Filter order in osa_params: x, y, z, psi.
    zeta_xy: Positive = _C.ref_zeta[0]
    omega_xy: Annotated[float, Field(gt=0, le=1e3)] = _C.ref_omega[0]   # paper omega_p
    zeta_z: Positive = _C.ref_zeta[2]
    omega_z: Annotated[float, Field(gt=0, le=1e3)] = _C.ref_omega[2]    # paper omega_z
    # The paper has no yaw filter; ours: critically damped, as fast as the position.
    zeta_yaw: Positive = _C.ref_zeta[3]
    omega_yaw: Annotated[float, Field(gt=0, le=1e3)] = _C.ref_omega[3]


Bound = Annotated[float, Field(ge=-1e6, le=1e6, allow_inf_nan=False)]
# How far (relative to its range) a U bound may lie inside the rotor box's image in rotor
# mode: the files round the image to 4-5 digits.
ROTOR_BOX_SLACK = 1e-3


class Controller(_Table):
    # "box": U_min <= U <= U_max (the paper, eq. 22); "rotor": the exact QP over
    # w = omega^2 in [omega_min^2, omega_max^2] (model.md §2e), the rotor box alone: a U box
    # given with it must contain the rotor box's image (Scenario._check_rotor_mode_bounds).
    constraints: Literal["box", "rotor"] = (
        "rotor" if _C.constraints == nat.lib.OSA_CONSTRAINTS_ROTOR else "box")
    # Paper bounds, model.md §2e.
    U_min: tuple[Bound, Bound, Bound, Bound] = tuple(_C.U_min)
    U_max: tuple[Bound, Bound, Bound, Bound] = tuple(_C.U_max)
    # Rotor limits the controller assumes; default = [vehicle] omega_min/max.
    omega_min: NonNegative | None = None
    omega_max: Annotated[float, Field(gt=0, le=1e5)] | None = None
    # osa-flight's shared rotor allocation: the share of the yaw demand served before the
    # thrust (model.md §2e′, "A yaw share"); 0, the default, is yaw last. Ignored by the
    # controllers without it.
    yaw_share: Annotated[float, Field(ge=0, le=1)] = _C.yaw_share
    attitude: Attitude = Attitude()
    altitude: Altitude = Altitude()
    position: Position = Position()
    reference: Reference = Reference()

    @model_validator(mode="after")
    def _check(self):
        for k, (lo, hi) in enumerate(zip(self.U_min, self.U_max)):
            if lo >= hi:
                raise ValueError(f"U_min[{k}] = {lo} must be < U_max[{k}] = {hi}")
        return self


class Setpoint(_Table):
    t: NonNegative
    x: Coordinate = 0.0
    y: Coordinate = 0.0
    z: Coordinate = 0.0
    yaw: Annotated[float, Field(ge=-math.pi, le=math.pi)] = 0.0


class Scenario(_Table):
    name: str | None = None
    description: str | None = None
    simulation: Simulation = Simulation()
    vehicle: Vehicle = Vehicle()
    model: VehicleModel = VehicleModel()
    payload: Payload = Payload()
    wind: Wind = Wind()
    noise: Noise = Noise()
    sensing: Sensing = Sensing()
    estimator: Estimator = Estimator()
    controller: Controller = Controller()
    setpoints: Annotated[list[Setpoint], Field(min_length=1, max_length=100000)]

    @model_validator(mode="after")
    def _check(self):
        times = [s.t for s in self.setpoints]
        if times[0] != 0.0:
            raise ValueError("setpoints: the first setpoint must be at t = 0")
        for a, b in zip(times, times[1:]):
            if not b > a:
                raise ValueError(f"setpoints: times must increase strictly (got {a} then {b})")
        if self.payload.kind == "mass" and self.simulation.plant != "rigid":
            raise ValueError('payload.kind = "mass" needs simulation.plant = "rigid" '
                             "(the paper plant only knows a weight L(t), model.md §1a)")
        self._check_rotor_mode_bounds()
        self._check_estimator_noise()
        self._check_sensor_rates()
        return self

    def _check_sensor_rates(self) -> None:
        """The sensors sample on the plant step grid; the latency fits the queue."""
        sens = self.sensing
        if sens.model != "imu+position":
            return
        dt = self.simulation.plant_dt
        rate, _, latency, _ = sens.position.values()
        for name, r in (("sensing.imu_rate", sens.imu_rate), ("sensing.position.rate", rate)):
            if not 1.0 <= r * dt * MAX_STEPS_PER_PERIOD:  # also r * dt = 0 (underflow)
                raise ValueError(
                    f"{name} = {r:g} Hz: its period is more than {MAX_STEPS_PER_PERIOD:,} "
                    f"steps of simulation.dt_plant = {dt:g} s")
            steps = 1.0 / (r * dt)
            if steps < 1 - 1e-9 or abs(steps - round(steps)) > 1e-9 * steps:
                raise ValueError(
                    f"{name} = {r:g} Hz: its period must be a whole multiple of "
                    f"simulation.dt_plant = {dt:g} s (the sensors sample at plant steps)")
        in_flight = nat.lib.OSA_SIM_POSITION_QUEUE - 2
        if latency * rate > in_flight:
            raise ValueError(
                f"sensing.position.latency = {latency:g} s at {rate:g} Hz keeps more than "
                f"{in_flight} samples in flight (OSA_SIM_POSITION_QUEUE); at most "
                f"{in_flight / rate:g} s")
        # the translational filter reaches OSA_PF_MAX_DELAY_STEPS IMU samples back, and a
        # sample waits up to one IMU interval for the filters' next step
        reach = (nat.lib.OSA_PF_MAX_DELAY_STEPS - 1) / sens.imu_rate
        if self.estimator.enabled and latency > reach:
            raise ValueError(
                f"sensing.position.latency = {latency:g} s is beyond the translational "
                f"filter's reach at sensing.imu_rate = {sens.imu_rate:g} Hz "
                f"({nat.lib.OSA_PF_MAX_DELAY_STEPS} samples: at most {reach:g} s)")

    def _check_estimator_noise(self) -> None:
        """The filters' R is the sensors' stated variance: the IMU's must be positive (under
        "paper" a noise-free signal is trusted to estimator.sigma_floor instead)."""
        if not self.estimator.enabled or self.sensing.model != "imu+position":
            return
        for name in ("gyro_noise_density", "accel_noise_density"):
            if getattr(self.sensing, name) == 0.0:
                raise ValueError(f"estimator.enabled = true needs sensing.{name} > 0 (the "
                                 "filters' noise is the sensors', model.md §5)")

    def _check_rotor_mode_bounds(self) -> None:
        """In rotor mode the rotor box is the constraint set (osa.h); a U box written in the
        file must not cut its image, or the file would promise a bound the core does not
        honour (docs/decisions.md, "U bounds in rotor mode")."""
        ctl = self.controller
        given = {"U_min", "U_max"} & ctl.model_fields_set
        if ctl.constraints != "rotor" or not given:
            return
        from .params import osa_params  # noqa: PLC0415 (params imports this module)
        c = nat.new("osa_controller")
        nat.lib.osa_init(c, osa_params(self))
        lo, hi = nat.ffi.new("osa_real[4]"), nat.ffi.new("osa_real[4]")
        nat.lib.osa_command_box(c, lo, hi)
        for k in range(4):
            slack = ROTOR_BOX_SLACK * (hi[k] - lo[k])
            if "U_max" in given and ctl.U_max[k] < hi[k] - slack:
                raise ValueError(
                    f"controller.U_max[{k}] = {ctl.U_max[k]:g} cuts the rotor box, whose image "
                    f"reaches {hi[k]:.6g}: with constraints = \"rotor\" the rotor limits are the "
                    "constraint set; set the rotor limits instead, or use constraints = \"box\"")
            if "U_min" in given and ctl.U_min[k] > lo[k] + slack:
                raise ValueError(
                    f"controller.U_min[{k}] = {ctl.U_min[k]:g} cuts the rotor box, whose image "
                    f"reaches down to {lo[k]:.6g}: with constraints = \"rotor\" the rotor limits "
                    "are the constraint set; set the rotor limits instead, or use "
                    "constraints = \"box\"")

    def warnings(self) -> list[str]:
        """Valid but suspicious input, one line each naming the field: a release or a
        setpoint after the end of the run (never reached), a log above LOG_WARN_BYTES, a U
        bound the rotors cannot deliver (rotor_reach.box_warnings)."""
        end = self.simulation.duration
        out = []
        release = self.payload.release_time
        if release is not None and release >= end:
            out.append(f"payload.release_time = {release:g} s is not before the end of the run "
                       f"(simulation.duration = {end:g} s): the payload is never released and "
                       "no delivery is judged")
        for k, sp in enumerate(self.setpoints):
            if sp.t >= end:
                out.append(f"setpoints[{k}].t = {sp.t:g} s is not before the end of the run "
                           f"(simulation.duration = {end:g} s): the setpoint is never flown")
        if self.sensing.model == "imu+position" and not self.estimator.enabled:
            out.append('sensing.model = "imu+position" without [estimator] enabled = true: '
                       "the controller gets only the delayed position and yaw (zeros for "
                       "velocity, tilt and rates)")
        log_bytes = self.n_ticks * nat.LOG_NCOLS * 8
        if log_bytes > LOG_WARN_BYTES:
            out.append(f"simulation.duration = {end:g} s at dt_control = "
                       f"{self.simulation.dt_control:g} s: the log of {self.n_ticks} ticks will "
                       f"need {log_bytes / 2**30:.1f} GiB in memory (more than "
                       f"{LOG_WARN_BYTES / 2**30:g} GiB), and its CSV more on disk")
        from .rotor_reach import box_warnings  # noqa: PLC0415 (it builds osa_params)
        return out + box_warnings(self)

    # --- derived values used by params, feasibility and metrics ---

    def model_value(self, name: str):
        """A controller-model parameter: [model] if given, else [vehicle]'s."""
        v = getattr(self.model, name)
        return getattr(self.vehicle, name) if v is None else v

    @property
    def n_ticks(self) -> int:
        return int(round(self.simulation.duration / self.simulation.dt_control))

    @property
    def payload_weight(self) -> float:
        return self.payload.weight(self.vehicle.gravity)

    def setpoint_at(self, t: float) -> Setpoint:
        current = self.setpoints[0]
        for s in self.setpoints:
            if s.t <= t + 1e-12:
                current = s
        return current


# --- loading and error messages ------------------------------------------------

def _range_text(meta: list[Any]) -> str | None:
    lo = hi = None
    for m in meta:
        for attr, sym in (("gt", "("), ("ge", "[")):
            if getattr(m, attr, None) is not None:
                lo = (sym, getattr(m, attr))
        for attr, sym in (("lt", ")"), ("le", "]")):
            if getattr(m, attr, None) is not None:
                hi = (sym, getattr(m, attr))
    if lo is None and hi is None:
        return None
    def num(v):  # an integer bound exactly (the seed's 2^64 - 1), a float one short
        return str(v) if isinstance(v, int) else format(v, "g")
    left = f"{lo[0]}{num(lo[1])}" if lo else "(-inf"
    right = f"{num(hi[1])}{hi[0]}" if hi else "inf)"
    return f"{left}, {right}"


def _field_info(loc: tuple) -> tuple[type[BaseModel] | None, Any]:
    """Walk the models along an error location: (model holding the last key, its FieldInfo)."""
    model: Any = Scenario
    info = None
    holder = None
    for key in loc:
        if isinstance(key, int):
            continue
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            return holder, info
        fields = model.model_fields
        if key not in fields:
            return model, None
        holder, info = model, fields[key]
        ann = info.annotation
        model = _inner_model(ann)
    return holder, info


def _inner_model(ann):
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in getattr(ann, "__args__", ()) or ():
        m = _inner_model(arg)
        if m is not None:
            return m
    return None


def _element_meta(info) -> list[Any]:
    """Range metadata of a field, or of its elements if it is a tuple/optional of them."""
    meta = list(info.metadata)
    if meta:
        return meta
    stack = [info.annotation]
    while stack:
        ann = stack.pop()
        if hasattr(ann, "__metadata__"):
            for m in ann.__metadata__:
                if hasattr(m, "metadata"):
                    meta += list(m.metadata)
                else:
                    meta.append(m)
            if meta:
                return meta
        stack += list(getattr(ann, "__args__", ()) or ())
    return meta


def _format_errors(exc: ValidationError) -> list[str]:
    lines = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        # pydantic adds the validator/union branch name; drop non-field parts.
        path = ".".join(str(k) if not isinstance(k, int) else f"[{k}]" for k in loc)
        path = path.replace(".[", "[") or "(top level)"
        kind = err["type"]
        holder, info = _field_info(loc)
        if kind == "extra_forbidden":
            allowed = ", ".join(holder.model_fields) if holder is not None else ""
            lines.append(f"{path}: unknown key (allowed here: {allowed})")
            continue
        if kind == "missing":
            lines.append(f"{path}: required field is missing")
            continue
        msg = err["msg"]
        if kind == "finite_number":
            lines.append(f"{path}: must be finite (got {err.get('input')!r})")
            continue
        if kind == "value_error":
            msg = msg.removeprefix("Value error, ")
            lines.append(f"{path}: {msg}" if path != "(top level)" else msg)
            continue
        rng = _range_text(_element_meta(info)) if info is not None else None
        got = err.get("input")
        if kind == "tuple_type" and info is not None:
            items = get_args(info.annotation)  # tuple[X, X, X]: TOML writes [x, y, z]
            msg = (f"must be an array of {len(items)} numbers" if items and ... not in items
                   else "must be an array")
        text = f"{path}: {msg}"
        if rng:
            text += f"; allowed range {rng}"
        if got is not None and not isinstance(got, dict):
            text += f" (got {got!r})"
        lines.append(text)
    return lines


def parse_scenario(data: dict, source: str = "<scenario>") -> Scenario:
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(source, _format_errors(exc)) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a TOML scenario; raises ScenarioError naming each bad field."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(str(path), [f"cannot read file: {exc.strerror}"]) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), [f"not a UTF-8 text file (byte {exc.start}: "
                                        f"{exc.reason}); a scenario is a TOML file"]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(str(path), [f"not valid TOML: {exc}"]) from None
    return parse_scenario(data, str(path))
