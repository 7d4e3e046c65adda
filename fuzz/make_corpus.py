"""Writes the committed seed corpus of the libFuzzer harnesses, fuzz/corpus/<harness>/.

Each seed is a hand-made valid input in the byte layout of its harness (the
comment at the top of each fuzz/fuzz_*.c and fuzz/fuzz_input.h): the header
bytes choose the case, and the real fields that follow are (op, mag) pairs,
where (0, 0) is a field's nominal value; and the inputs of fixed findings
(FINDINGS, docs/fuzzing.md), so that every run checks them again. The fuzzer starts from these and
keeps what it finds in build-fuzz/corpus/ (never in the repository).

    python3 fuzz/make_corpus.py        # rewrites fuzz/corpus/
"""
from pathlib import Path
import shutil
import struct

CORPUS = Path(__file__).resolve().parent / "corpus"

# fuzz_input.h: op 3 gives (mag - 128) / 16, op 5 a special value (mag % 8:
# 0, -0, NaN, +inf, -inf, DBL_MAX, a denormal, 1e-300), op 1 a scaling 2^((mag-128)/8).
NAN, INF, DBL_MAX = (5, 2), (5, 3), (5, 5)
ZERO = (5, 0)

# fuzz_osa_update.c: real fields of osa_params in the order they are read
# (vehicle 9, h 4, Qbar upper triangle 15, R upper triangle 10, integral_limit,
# h_pos, Q_pos 4, R_pos 4, max_tilt, ref_zeta 4, ref_omega 4, U bounds 8,
# omega_min, omega_max), then per tick 12 measurement + 4 setpoint + dt.
OSA_HEADER = 4
OSA_PARAM_REALS = 9 + 4 + 15 + 10 + 1 + 1 + 4 + 4 + 1 + 4 + 4 + 8 + 2
OSA_TICK_REALS = 12 + 4 + 1
OSA_R01 = 9 + 4 + 15 + 1  # R[0][1], the second entry of R's upper triangle


def osa_input(ticks=8, mode=0, law=0, switches=3, params=None, tick0=None):
    """ticks 1..8; mode 0 box / 1 rotor; law bit 0: 2b (0) / 2a (1), bits 1-2 the rotor
    allocation, bit 3 offset-free; switches bit 0 integral, bit 1 anti-windup; params /
    tick0: {real index: (op, mag)} (tick0's offsets for law < 2 only)."""
    b = bytearray([ticks - 1, mode, law, switches])
    b += bytes(2 * (OSA_PARAM_REALS + ticks * OSA_TICK_REALS))
    for i, (op, mag) in (params or {}).items():
        b[OSA_HEADER + 2 * i: OSA_HEADER + 2 * i + 2] = bytes([op, mag])
    base = OSA_HEADER + 2 * OSA_PARAM_REALS
    for i, (op, mag) in (tick0 or {}).items():
        b[base + 2 * i: base + 2 * i + 2] = bytes([op, mag])
    return bytes(b)


# (harness, name, hex bytes) of the inputs of the findings, as libFuzzer wrote them.
FINDINGS = (
    ("fuzz_box_qp", "finding-free-row-not-stationary",  # x_3 free, r_3 = -2.16e9
     "030c0c0c0c030c0c0c000220039e600000000001cc01c80100c8c80e0c0c0c0c0c0c0c0c0c2b8c0c0c0c0c0c"
     "0c0c0c0c0c0c0c8c0c0c0c0c0c0c0c0c0c0c0c080c0c0c0c0c0100020000000c0c0c0c0c0c0c0c0e0c0c0c0c"
     "0c0c0c07000220039e600000000001cc01c80100c8c8000100004c00000000000000462b0c0c0001c801c800"
     "0000"),
    ("fuzz_rotor_qp", "finding-exhaustive-overflowing-objective",  # g = +-1.35e302, box 4.5e307
     "4a00006a28000000010000010000100000000000fd0505005c1000000000dfdfdfdfdfdfdfdfdfdfdfdfdfdf"
     "dfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdf"
     "dfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdfdf00fd0505005c5c5c5c5c5c5c5c5c5c5c5c5c"
     "5c5c5c5c5c5c"),
    ("fuzz_box_qp", "refinement-rows-of-1e124",  # gradient rows of 1e124 beside 7
     "0300000000003000ffffff1e00ccccccccccccccccccccccccccccccccccccccccccccc4cccccccccccccccc"
     "343acccccccbcccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc0108cccccccccc44"
     "44440300021a00000000300100002c0c00041a00007d7dcccccc44"),
    ("fuzz_rotor_qp", "refinement-ill-conditioned-free-block",  # x_1 at its bound, r_1 ~ 0
     "00000404000000044b1c000000000101ff"),
    ("fuzz_box_qp", "finding-ill-conditioned-block-bound-multiplier",  # x_2 at 724, r_2 = 1.4e117
     "0300000000003000ffff071e00ccccccccccccccccccccccccccccccccccccccccccccc4cccccccccccccccc"
     "343acccccccbcccccccccccccccccccccccccccccccccccccccccc8ccccccccccccccccc0108cccccccccc44"
     "44440300021a00000000300100002c0c00041a00f87d7de1e1e1e1e1e1e1e1e1e1e1e1e1e1e1e1e1e1cccccc"
     "44"),
    ("fuzz_box_qp", "finding-ill-conditioned-block-exhaustive",  # x_1 at its bound, r_1 = -1.1e129
     "0300000000003000ffffff1e00ccccccffff1e00cccccccccccccccccccccccccccccccccccccccc0108cccc"
     "cccccc444444034f00021a00000000ccccccc4cccccccccccccccc343acccccccbcccccccccccccccccccccc"
     "cccccccccccccccccccccccccccccccccccccc0108cccccccccc4444440300021a00000000300100002c0c00"
     "041a000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
     "00000000000000000000000000000000007dcccccccccccccccccccccccccccccccccc0108cccccccccc4444"
     "44034f00021a00000000ccccccc4cccccccccccccccc343acccccccbcccccccccccccccccccccccccccccccc"
     "cccccccccccccccccccccccccccc0108cccccccccc4444440300021a00000000300100002c0c00041a000000"
     "0000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
     "0000000000000000000000007d7dcccccc44"),
    ("fuzz_box_qp", "finding-ill-conditioned-block-fallback",  # x_1 at 1 where x = 0 is optimal
     "030c0c0c0c030c0c0c000220039e60000000000c0c0c0c0c2b8c0c0c0c0c0c0c0c0c0c0c0c0c8cd20c0c0c0c"
     "0c0c00020c000000f60c0c0c0c0c01000c030c0c0c000220039e60000000000c0c0c0c0c2b8c0c0c0c0c0c0c"
     "0c0c0c0c0c0c8cd20c0c0c0c0c0c020000000c0c0c0c0c0c0c0c0e0c0c0c0c0c4c0c07000220039e60000700"
     "0001cc01c80100cccc0000"),
    ("fuzz_box_qp", "finding-subnormal-box-spacing",  # x_0 in [0, 1.4e-322], optimum 4.6e-334
     "0d000000876340401dde1dde1dc01ddec0de1de0d41d"),
    ("fuzz_box_qp", "finding-subnormal-scaled-box",  # x_1 at 1.4e-322, r_1 = +2.6e-309
     "0d00000087632b401dde1dc01ddec0de1dc01ddec0de1de0d41d"),
    ("fuzz_box_qp", "finding-coupling-scaled-to-zero",  # x_0 at its upper bound, r_0 = +4.5e-233
     "0d000000876340401dde1dde1dc01ddec0de1de0d40c0c0c0c2b8c0c0c0c0c0c0c0c0c0c0cd20c0c8c0c0c0c"
     "0c0c0c1d"),
    ("fuzz_box_qp", "finding-subnormal-free-component",  # x_1 at 5 units of 2^-1074, r_1 > 0
     "0d00000087632b401dde1d9e1ddec0de1dc01a21c0de1de0d41d"),
    ("fuzz_box_qp", "finding-coupled-free-step",  # x_0 at its upper bound, r_0 = +0.064
     "0200000b020200000000010dbb001dde1dde1d00ff0b000061310000655e5e5e0500000000ffff00799cbfbb"
     "001dde1dde1d009c00c0001dde1d"),
)


def seeds():
    yield "fuzz_osa_update", "box-law2b", osa_input()
    yield "fuzz_osa_update", "rotor-law2b", osa_input(mode=1)
    yield "fuzz_osa_update", "box-law2a-no-integral", osa_input(law=1, switches=0)
    yield "fuzz_osa_update", "rotor-coupled-R", osa_input(mode=1, params={OSA_R01: (3, 129)})
    yield "fuzz_osa_update", "nan-measurement", osa_input(tick0={0: NAN})
    yield "fuzz_osa_update", "huge-setpoint", osa_input(tick0={14: DBL_MAX})
    yield "fuzz_osa_update", "bad-params-mass-0", osa_input(params={0: ZERO})
    yield "fuzz_osa_update", "upside-down", osa_input(tick0={6: (3, 128 + 50)})  # phi = 3.1 rad
    # the law byte's bits 1-2: the rotor allocation order (1 prioritized, 2 attitude first,
    # 3 shared: attitude_share read after the params), bit 3: offset-free (the disturbance
    # estimate read with each tick's measurement), bit 4: a yaw share read after
    # attitude_share, bit 5: altitude first (its lateral_margin read last), bit 6: the raw
    # law byte as altitude_priority (rejected); reads past the end are nominal
    for law, name in ((2, "prioritized"), (4, "attitude-first"), (6, "shared"),
                      (14, "shared-offset-free"), (30, "shared-offset-free-yaw-share"),
                      (46, "shared-offset-free-altitude-first")):
        yield "fuzz_osa_update", f"rotor-{name}", osa_input(mode=1, law=law)
    yield "fuzz_osa_update", "box-offset-free", osa_input(law=8)

    # fuzz_estimator.c: byte 0 gives the ticks (1 + b % 8) and, bit 3 clear, a reset; then the
    # params (9 vehicle, 12 sigmas, 4 intensities, 4 initial sigmas), the reset measurement
    # (12), per tick measurement (12), U (4), dt.
    est_params = 9 + 12 + 4 + 4
    yield "fuzz_estimator", "hover", bytes([7]) + bytes(2 * (est_params + 12 + 8 * 17))
    yield "fuzz_estimator", "no-reset", bytes([7 | 8]) + bytes(2 * (est_params + 8 * 17))
    tick0 = 1 + 2 * (est_params + 12)
    yield "fuzz_estimator", "nan-measurement", (bytes([7]) + bytes(tick0 - 1) + bytes([5, 2])
                                                + bytes(2 * 8 * 17))
    yield "fuzz_estimator", "payload-thrust", (bytes([7]) + bytes(tick0 - 1 + 2 * 12) + bytes([1, 140])
                                               + bytes(2 * 8 * 17))

    # fuzz_attitude_filter.c: 7 params and the reset quaternion (4) as pairs, then up to 16
    # operations: a byte (0 predict: gyro 3 + dt; 1 accelerometer: f_m 3 + a_world 3; 2 yaw),
    # then its inputs as pairs.
    att_head = bytes(2 * (7 + 4))
    att_len = (4, 6, 1)
    yield "fuzz_attitude_filter", "gyro-only", att_head + b"".join(bytes([0]) + bytes(8) for _ in range(16))
    yield "fuzz_attitude_filter", "gyro-accel-yaw", att_head + b"".join(
        bytes([k % 3]) + bytes(2 * att_len[k % 3]) for k in range(16))
    yield "fuzz_attitude_filter", "spinning", att_head + b"".join(
        bytes([0, 3, 160, 0, 0, 0, 0, 0, 0]) for _ in range(16))  # 2 rad/s about x

    # fuzz_position_filter.c: 12 params and the reset position (3) as pairs, then up to 24
    # operations: a byte (even: IMU q 4 + f_m 3 + U1 + dt; odd: position 3 + latency), then its
    # inputs as pairs. All nominal: hovering, positions 10 ms late.
    pf_head = bytes(2 * (12 + 3))
    pf_imu, pf_pos = bytes([0]) + bytes(2 * 9), bytes([1]) + bytes(2 * 4)
    yield "fuzz_position_filter", "hover-mocap", pf_head + (4 * pf_imu + pf_pos) * 4 + 4 * pf_imu
    yield "fuzz_position_filter", "nan-accelerometer", (pf_head + 6 * pf_imu + bytes([0]) + bytes(2 * 4)
                                                        + bytes([5, 2]) + bytes(2 * 4) + pf_pos)
    yield "fuzz_position_filter", "late-gnss", pf_head + 12 * pf_imu + bytes([1]) + bytes(6) + bytes([3, 130])

    # fuzz_lqr.c: byte 0 gives the ticks (1 + b % 8), bit 3 a reset, bit 4 anti-windup, bit 5
    # disturbance_ff; then the params as pairs (9 vehicle, 52 K, 4 U_hover, i_limit, 4 + 4
    # filters, 4 + 4 box, max_tilt) and per tick 23 pairs (pos, vel, euler, rate, force_ext,
    # torque_ext, set-point 4, dt).
    lqr_params, lqr_tick = 9 + 52 + 4 + 1 + 8 + 8 + 1, 23
    yield "fuzz_lqr", "hover", bytes([7 | 16]) + bytes(2 * (lqr_params + 8 * lqr_tick))
    # y 7.9 m off the set-point ((3, 255): (255 - 128) / 16): the roll row asks beyond max_tilt
    yield "fuzz_lqr", "tilt-limited", (bytes([7 | 16 | 32]) + bytes(2 * lqr_params + 2)
                                       + bytes([3, 255]) + bytes(2 * (lqr_tick - 2) + 2 * 7 * lqr_tick))

    # fuzz_box_qp.c: byte 0 gives n = 1 + b % 4 (b % 32 == 31: an invalid n), byte 1 the form of H.
    for n in range(1, 5):
        for form, name in enumerate(("gram", "symmetric", "general", "diagonal")):
            yield "fuzz_box_qp", f"n{n}-{name}", bytes([n - 1, form]) + bytes(80)
    # form 0 reads mu, M (n * n) as pairs and the 4 scale bytes, then g: |g| = 512 puts x on its bounds
    yield "fuzz_box_qp", "n4-active-bounds", bytes([3, 0]) + bytes(2 * 17 + 4) + bytes([1, 200] * 4) + bytes(16)
    yield "fuzz_box_qp", "invalid-n", bytes([31])

    # fuzz_rotor_qp.c: no header; all nominal is the OS4 near hover.
    yield "fuzz_rotor_qp", "hover", bytes(40)
    yield "fuzz_rotor_qp", "coupled", bytes(12) + bytes([3, 130]) + bytes(26)
    yield "fuzz_rotor_qp", "thrust-demand-high", bytes(14) + bytes([1, 200]) + bytes(24)
    # alpha, beta, R (4), coupling, g_U (4), omega_min, omega_max: omega_min = 100.0 as a raw double
    yield "fuzz_rotor_qp", "omega-min-100", bytes(22) + bytes([4]) + struct.pack("<d", 100.0) + bytes(2)
    # fuzz_rotor_alloc.c: header (order % 3, layout (byte / 3) % 2), then 14 reals: alpha,
    # beta, H00, H11, H22, H33, coupling, Uf 4, omega_min, omega_max, sigma.
    def alloc(head, **fields):
        reals = [bytes(2)] * 14
        for k, pair in fields.items():
            reals[int(k[1:])] = bytes(pair)
        return bytes([head]) + b"".join(reals)
    for head, order in ((0, "thrust-first"), (1, "attitude-first"), (2, "shared"), (5, "shared-x")):
        yield "fuzz_rotor_alloc", f"hover-{order}", alloc(head)
        # thrust beyond the rotors (Uf1 x 2^2), with a roll demand of 1.5 N m
        yield "fuzz_rotor_alloc", f"saturated-{order}", alloc(head, f7=(1, 144), f8=(3, 152))
    yield "fuzz_rotor_alloc", "coupled-omega-min", alloc(2, f6=(3, 136), f11=(3, 255), f8=(3, 170))

    # Inputs that broke the QP (docs/fuzzing.md, "Findings"; each is also a case of
    # tests/c/test_core_fuzz_findings.c), and two that broke a first version of the
    # refinement of box_qp4.c's eval_set (refining every failing point, keeping the result
    # whatever it was): every fuzzing run, CI's too, starts from them.
    for harness, name, data in FINDINGS:
        yield harness, name, bytes.fromhex(data)

    # fuzz_sim.c: byte 0 kind (0 valid, 1 valid + one corruption, 3 raw; raw bytes 0 are the
    # nominal valid configuration), byte 1 the
    # switches of a valid configuration (bit 0 rigid, 1 ground, 2-3 wind, 4 two vehicles);
    # 0x80 bytes are the nominal values of a valid configuration.
    for sw, name in ((0, "paper"), (1, "rigid"), (2, "paper-ground"), (1 | 4, "rigid-wind-paper"),
                     (8, "paper-gust"), (1 | 12, "rigid-turbulence"), (16, "paper-two-vehicles")):
        yield "fuzz_sim", f"valid-{name}", bytes([0, sw]) + bytes([0x80] * 160)
    # kind 1: vehicle, field (12: mass), value (0: mass = 0) come first
    yield "fuzz_sim", "corrupt-mass", bytes([1, 0, 12, 0, 0]) + bytes([0x80] * 160)
    yield "fuzz_sim", "corrupt-turbulence-tau", bytes([1, 0, 11, 4, 1]) + bytes([0x80] * 160)
    yield "fuzz_sim", "raw-nominal", bytes([3]) + bytes(300)


def main():
    shutil.rmtree(CORPUS, ignore_errors=True)
    count = 0
    for harness, name, data in seeds():
        d = CORPUS / harness
        d.mkdir(parents=True, exist_ok=True)
        (d / name).write_bytes(data)
        count += 1
    print(f"{count} seeds in {CORPUS}")


if __name__ == "__main__":
    main()
