"""The paper's figures from our runs (matplotlib, Agg): PNG (150 dpi) and SVG.

One function per figure; each takes the runs of runner.run_all (name -> Run, with the log
columns in memory) and the output directory, and returns the PNG path. Conventions: states
solid, references dashed, targets dotted, the region outside a bound shaded grey, the payload
drop a vertical dotted line; legends name the scenario.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..certificate import error_signal  # noqa: E402

DPI = 150
C_MAIN, C_ALT, C_REF, C_BOUND = "#1f5fa8", "#d9731a", "black", "0.55"
plt.rcParams.update({
    "font.size": 9, "axes.titlesize": 9.5, "axes.labelsize": 9, "legend.fontsize": 7.5,
    "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.2, "svg.fonttype": "none",
    "figure.constrained_layout.use": True, "legend.framealpha": 0.85,
})


def _save(fig, out: Path, name: str) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    png = out / f"{name}.png"
    fig.savefig(png, dpi=DPI)
    # The layout is settled by the first save; a second constrained pass on the same figure can
    # collapse axes with legends above them, so the SVG reuses it.
    fig.set_layout_engine("none")
    fig.savefig(out / f"{name}.svg")
    plt.close(fig)
    return png


def _drop(ax, run, label=True):
    rel = run.scenario.payload.release_time
    if rel is not None and rel <= run.cols["t"][-1]:
        ax.axvline(rel, color="0.35", ls=":", lw=1.0,
                   label=f"payload drop (t = {rel:g} s)" if label else None)


def _shade_bounds(ax, lo, hi, pad=0.08, label="outside the bounds"):
    """Grey outside [lo, hi]; the y-range covers the bounds with a margin."""
    y0, y1 = ax.get_ylim()
    span = hi - lo
    y0, y1 = min(y0, lo - pad * span), max(y1, hi + pad * span)
    ax.axhspan(hi, y1 + 10 * span, color=C_BOUND, alpha=0.25, lw=0, label=label)
    ax.axhspan(y0 - 10 * span, lo, color=C_BOUND, alpha=0.25, lw=0)
    ax.set_ylim(y0, y1)


def _legend_above(ax, ncol=3, fontsize=7):
    """Legend in a strip above the axes, so that it never hides a curve."""
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.01, 1.0, 0.1), mode="expand",
              ncol=ncol, borderaxespad=0.0, frameon=False, fontsize=fontsize)


def _mean(x, n=25):
    """Centred running mean over n ticks (0.25 s at 100 Hz), to read a noisy command."""
    k = np.ones(n) / n
    return np.convolve(np.pad(x, (n // 2, n - 1 - n // 2), mode="edge"), k, mode="valid")


def _legend_name(run) -> str:
    return run.scenario.name or run.name


def fig2(runs, out: Path) -> Path:
    a, b = runs["paper-fig2"], runs["paper-fig2-integral"]
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.3), sharey=True)
    for ax, run, title in ((axes[0], a, "without integral action (law 2a, eq. 8)"),
                           (axes[1], b, "with integral action (law 2b, eq. 19)")):
        c = run.cols
        ax.plot(c["t"], c["z"], color=C_MAIN, label=f"z  ({_legend_name(run)})")
        ax.plot(c["t"], c["z_ref"], color=C_REF, ls="--", lw=1.0, label="z_ref (filtered)")
        target = run.scenario.setpoints[0].z
        ax.axhline(target, color="0.4", ls=(0, (1, 2)), lw=0.9, label=f"target {target:g} m")
        _drop(ax, run)
        ax.set_title(title)
        ax.set_xlabel("time t [s]")
        rep = run.summary["reproduction"]
        if "analytic_steady_state" in rep:
            e = rep["analytic_steady_state"]["e_ss_m"]
            w0, w1 = rep["steady_state_before_drop"]["window_s"]
            tt = c["t"][(c["t"] >= 4.0) & (c["t"] < w1)]
            zr = c["z_ref"][(c["t"] >= 4.0) & (c["t"] < w1)]
            ax.plot(tt, zr + e, color="#b2182b", ls=(0, (4, 1.5)), lw=1.4,
                    label=f"z_ref + analytic e_ss ({e:+.3f} m)")
    axes[0].set_ylabel("altitude z [m]")
    axes[0].legend(loc="lower right")
    axes[1].legend(loc="lower right")
    fig.suptitle("Fig. 2 — take-off to 4 m with an unknown 6 N payload, dropped at 8 s "
                 "(no wind, no noise, no bounds)", fontsize=9.5)
    return _save(fig, out, "fig2_altitude_payload")


def fig3(runs, out: Path) -> Path:
    run = runs["paper-mission-feasible"]
    c = run.cols
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 5.6), sharex=True)
    for ax, k, lab in zip(axes, ("phi", "theta", "psi"),
                          ("roll φ [deg]", "pitch θ [deg]", "yaw ψ [deg]")):
        ax.plot(c["t"], np.degrees(c[f"{k}_ref"]), color="0.45", ls="--", lw=0.5,
                label=(f"{k}_ref (per tick, carries the position noise)" if k != "psi"
                       else "psi_ref (yaw filter)"), zorder=1)
        ax.plot(c["t"], np.degrees(c[k]), color=C_MAIN, lw=1.0, label=f"{k}  ({_legend_name(run)})",
                zorder=3)
        _drop(ax, run, label=(k == "phi"))
        ax.set_ylabel(lab)
        _legend_above(ax, ncol=3)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"Fig. 3 — attitude during the mission (wind, noise, U1_max = "
                 f"{run.scenario.controller.U_max[0]:g} N); φ_ref, θ_ref from the position loop",
                 fontsize=9.5)
    return _save(fig, out, "fig3_attitude_mission")


def fig4(runs, out: Path) -> Path:
    a, b = runs["paper-mission-feasible"], runs["paper-mission"]
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 6.6), sharex=True)
    for ax, k in zip(axes, ("x", "y", "z")):
        ax.plot(a.cols["t"], a.cols[k], color=C_MAIN, label=f"{k}  {_legend_name(a)} (U1_max = "
                f"{a.scenario.controller.U_max[0]:g} N)")
        ax.plot(b.cols["t"], b.cols[k], color=C_ALT, lw=1.0, alpha=0.9,
                label=f"{k}  {_legend_name(b)} (as stated, U1_max = "
                f"{b.scenario.controller.U_max[0]:g} N)")
        ax.plot(a.cols["t"], a.cols[f"{k}_ref"], color=C_REF, ls="--", lw=0.9, label=f"{k}_ref")
        _drop(ax, a, label=(k == "z"))
        ax.set_ylabel(f"{k} [m]")
    _legend_above(axes[0], ncol=2)
    _legend_above(axes[2], ncol=2)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle("Fig. 4 — position during the mission: (−1, −1, 4), then (0, 0, 4), drop at 20 s, "
                 "then (0, 0, 0.5)", fontsize=9.5)
    return _save(fig, out, "fig4_position_mission")


def fig5(runs, out: Path) -> Path:
    a, b = runs["paper-mission-feasible"], runs["paper-mission"]
    fig, axes = plt.subplots(5, 1, figsize=(7.5, 9.0), sharex=True)
    units = ("U1 thrust [N]", "U1 thrust [N]", "U2 roll [N]", "U3 pitch [N]", "U4 yaw [N m]")
    hover = a.scenario.vehicle.mass * a.scenario.vehicle.gravity + a.scenario.payload_weight
    for row, ax in enumerate(axes):
        run = b if row == 1 else a
        i = 0 if row <= 1 else row - 1
        k = f"U{i + 1}"
        lo, hi = run.scenario.controller.U_min[i], run.scenario.controller.U_max[i]
        frac = run.summary["fraction_at_bound"][k]
        ax.plot(run.cols["t"], run.cols[k], color=C_MAIN if row != 1 else C_ALT, lw=0.4,
                alpha=0.55, label=f"{k}  {_legend_name(run)}" + (" (as stated)" if row == 1 else "")
                + f", {100 * frac:.1f} % of the time at a bound")
        ax.plot(run.cols["t"], _mean(run.cols[k]), color="black", lw=0.9,
                label="0.25 s running mean")
        if i == 0:
            ax.axhline(hover, color="#2b8c3e", ls=":", lw=1.2,
                       label=f"M g + L = {hover:.2f} N (hover with payload)")
        _shade_bounds(ax, lo, hi, label=f"outside [{lo:g}, {hi:g}]")
        _drop(ax, run, label=False)
        ax.set_ylabel(units[row])
        _legend_above(ax, ncol=2, fontsize=6.5)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle("Fig. 5 — commands during the mission and their bounds (shaded: not allowed; "
                 "dotted vertical: payload drop)", fontsize=9.5)
    return _save(fig, out, "fig5_commands_mission")


def fig6(runs, out: Path) -> Path:
    a, b = runs["paper-fig6"], runs["paper-fig6-feasible"]
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.6), sharex=True)
    ax = axes[0]
    ax.plot(a.cols["t"], a.cols["z"], color=C_ALT, label=f"z  {_legend_name(a)} (as stated, "
            f"U1_max = {a.scenario.controller.U_max[0]:g} N)")
    ax.plot(b.cols["t"], b.cols["z"], color=C_MAIN, label=f"z  {_legend_name(b)} "
            f"(U1_max = {b.scenario.controller.U_max[0]:g} N)")
    ax.plot(a.cols["t"], a.cols["z_ref"], color=C_REF, ls="--", lw=0.9, label="z_ref")
    _drop(ax, a)
    ax.set_ylabel("altitude z [m]")
    _legend_above(ax, ncol=2)
    ax = axes[1]
    hover = a.scenario.vehicle.mass * a.scenario.vehicle.gravity + a.scenario.payload_weight
    ax.plot(b.cols["t"], b.cols["U1"], color=C_MAIN, lw=0.4, alpha=0.6,
            label=f"U1  {_legend_name(b)}")
    ax.plot(a.cols["t"], a.cols["U1"], color=C_ALT, lw=0.6, label=f"U1  {_legend_name(a)}")
    ax.axhline(a.scenario.controller.U_max[0], color=C_ALT, ls="--", lw=1.1,
               label=f"U1_max = {a.scenario.controller.U_max[0]:g} N (as stated)")
    ax.axhline(b.scenario.controller.U_max[0], color=C_MAIN, ls="--", lw=1.1,
               label=f"U1_max = {b.scenario.controller.U_max[0]:g} N (feasible)")
    ax.axhline(hover, color="#2b8c3e", ls=":", lw=1.3, label=f"M g + L = {hover:.2f} N (hover with 8 N)")
    ax.axhspan(-100, a.scenario.controller.U_min[0], color=C_BOUND, alpha=0.25, lw=0)
    ax.set_ylim(-0.5, b.scenario.controller.U_max[0] + 1.0)
    _drop(ax, a, label=False)
    ax.set_ylabel("thrust U1 [N]")
    ax.set_xlabel("time t [s]")
    _legend_above(ax, ncol=2, fontsize=6.5)
    fig.suptitle(f"Fig. 6 — 8 N payload with U1_max = {a.scenario.controller.U_max[0]:g} N: "
                 f"the loaded hover needs {hover:.2f} N", fontsize=9.5)
    return _save(fig, out, "fig6_heavy_payload")


def _rot(phi, theta, psi):
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    Rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    Ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    Rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    return Rz @ Ry @ Rx


def _draw_vehicle(ax, p, R, l, scale, payload, alpha=1.0):
    arms = np.array([[l, 0, 0], [0, -l, 0], [-l, 0, 0], [0, l, 0]]) * scale
    colors = ("#c0392b", "0.2", "0.2", "0.2")  # rotor 1 (front) in red
    ang = np.linspace(0, 2 * np.pi, 24)
    for k, a in enumerate(arms):
        w = p + R @ a
        ax.plot(*zip(p, w), color="0.15", lw=2.0, alpha=alpha)
        ring = np.stack([0.35 * l * scale * np.cos(ang), 0.35 * l * scale * np.sin(ang),
                         np.full_like(ang, 0.02 * scale)], axis=1)
        ring = (R @ (a + ring).T).T + p
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color=colors[k], lw=1.0, alpha=alpha)
    if payload:
        hang = p + R @ np.array([0, 0, -0.45 * l * scale])
        ax.plot(*zip(p, hang), color="#7a5230", lw=1.0, alpha=alpha)
        ax.scatter(*hang, s=40, marker="s", color="#a0522d", alpha=alpha, depthshade=False)


def fig7(runs, out: Path, t_show: float = 15.0) -> Path:
    run = runs["paper-mission-feasible"]
    c = run.cols
    k = int(np.searchsorted(c["t"], t_show - 1e-9))
    l = run.scenario.vehicle.arm_length
    R = _rot(c["phi"][k], c["theta"][k], c["psi"][k])
    p = np.array([c["x"][k], c["y"][k], c["z"][k]])
    carried = c["payload"][k] > 0
    # 3D axes and the layout engines do not mix: place them by hand (subplots_adjust below).
    fig = plt.figure(figsize=(9.6, 5.6), layout="none")
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(c["x"], c["y"], c["z"], color=C_MAIN, lw=0.9, label=f"path 0-40 s ({_legend_name(run)})")
    ax.plot(c["x_ref"], c["y_ref"], c["z_ref"], color=C_REF, ls="--", lw=0.8, label="reference")
    ax.plot(c["x"][:k + 1], c["y"][:k + 1], np.zeros(k + 1), color="0.6", lw=0.6,
            label=f"ground track to t = {c['t'][k]:g} s")
    _draw_vehicle(ax, p, R, l, 1.0, carried)
    ax.set_xlabel("x [m]", labelpad=2)
    ax.set_ylabel("y [m]", labelpad=2)
    ax.set_zlabel("z [m]", labelpad=2)
    ax.set_xlim(-1.5, 0.5)
    ax.set_ylim(-1.5, 0.5)
    ax.set_zlim(0, 4.8)
    ax.set_xticks([-1.5, -1.0, -0.5, 0.0, 0.5])
    ax.set_yticks([-1.0, -0.5, 0.0, 0.5])
    ax.tick_params(labelsize=7, pad=0)
    ax.set_box_aspect((1, 1, 1.6))
    ax.view_init(elev=22, azim=-58)
    ax.legend(loc="upper left", fontsize=6.5)
    ax.set_title("path, vehicle at true scale", fontsize=9)
    # close-up: 0.8 m cube around the vehicle
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    sel = np.abs(c["t"] - c["t"][k]) <= 1.0
    ax2.plot(c["x"][sel], c["y"][sel], c["z"][sel], color=C_MAIN, lw=1.0, label="path t ± 1 s")
    _draw_vehicle(ax2, p, R, l, 1.0, carried)
    ax2.scatter([], [], marker="s", color="#a0522d", label=f"payload ({c['payload'][k]:g} N)")
    ax2.plot([], [], color="#c0392b", label="rotor 1 (front, +x body)")
    ax2.plot([], [], color="0.2", label="rotors 2-4, arms")
    r = 0.4
    ctr = np.round(p, 1)
    ax2.set_xlim(ctr[0] - r, ctr[0] + r)
    ax2.set_ylim(ctr[1] - r, ctr[1] + r)
    ax2.set_zlim(ctr[2] - r, ctr[2] + r)
    ax2.set_xticks(ctr[0] + np.array([-0.3, 0.0, 0.3]))
    ax2.set_yticks(ctr[1] + np.array([-0.3, 0.0, 0.3]))
    ax2.set_zticks(ctr[2] + np.array([-0.3, 0.0, 0.3]))
    ax2.tick_params(labelsize=7, pad=0)
    ax2.set_xlabel("x [m]", labelpad=2)
    ax2.set_ylabel("y [m]", labelpad=2)
    ax2.set_zlabel("z [m]", labelpad=6)
    ax2.set_box_aspect((1, 1, 1))
    ax2.view_init(elev=22, azim=-58)
    ax2.legend(loc="upper left", fontsize=6.5)
    ax2.set_title(f"close-up at t = {c['t'][k]:g} s: φ = {np.degrees(c['phi'][k]):.1f}°, "
                  f"θ = {np.degrees(c['theta'][k]):.1f}°, ψ = {np.degrees(c['psi'][k]):.1f}°",
                  fontsize=9)
    fig.suptitle(f"Fig. 7 — the vehicle at t = {c['t'][k]:g} s, hovering at (0, 0, 4) with the "
                 f"payload before the drop (arm {l:g} m)", fontsize=9.5, y=0.99)
    fig.subplots_adjust(top=0.88, bottom=0.07, left=0.02, right=0.96, wspace=0.08)
    return _save(fig, out, "fig7_3d_view")


def fig_windup(runs, out: Path) -> Path:
    a, b = runs["windup-aw-off"], runs["windup-aw-on"]
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), sharex=True)
    for run, col, lab in ((a, C_ALT, "anti-windup off"), (b, C_MAIN, "anti-windup on")):
        c = run.cols
        axes[0].plot(c["t"], c["z"], color=col, label=f"z  {_legend_name(run)} ({lab})")
        axes[1].plot(c["t"], c["U1"], color=col, lw=0.9, label=f"U1  {_legend_name(run)}")
        axes[2].plot(c["t"], c["e_z0"], color=col, label=f"e_z0  {_legend_name(run)}")
    axes[0].plot(a.cols["t"], a.cols["z_ref"], color=C_REF, ls="--", lw=0.9, label="z_ref")
    axes[0].set_ylabel("altitude z [m]")
    _legend_above(axes[0], ncol=3)
    sc = a.scenario
    axes[1].axhline(sc.vehicle.mass * sc.vehicle.gravity + sc.payload_weight, color="#2b8c3e",
                    ls=":", lw=1.1, label="M g + L (hover with the 6 N payload)")
    _shade_bounds(axes[1], sc.controller.U_min[0], sc.controller.U_max[0],
                  label=f"outside [{sc.controller.U_min[0]:g}, {sc.controller.U_max[0]:g}] N")
    axes[1].set_ylabel("thrust U1 [N]")
    _legend_above(axes[1], ncol=2)
    axes[2].set_ylabel("integral e_z0 [m s]")
    _legend_above(axes[2], ncol=2)
    axes[2].set_xlabel("time t [s]")
    for ax in axes:
        _drop(ax, a, label=(ax is axes[0]))
    fig.suptitle("Integral windup: 6 N payload, U1 at its bound during the climb, drop at 15 s",
                 fontsize=9.5)
    return _save(fig, out, "fig_windup")


def fig_certificate(runs, out: Path, certs: dict) -> Path:
    names = [n for n in ("paper-mission-feasible", "paper-fig2") if n in certs]
    fig, axes = plt.subplots(1, len(names), figsize=(8.0, 4.4), squeeze=False)
    for ax, name in zip(axes[0], names):
        run, cert = runs[name], certs[name]
        _, nE = error_signal(run.cols, run.scenario)
        t = run.cols["t"]
        ax.semilogy(t, np.maximum(nE, 1e-6), color=C_MAIN, lw=0.7, label=f"‖E(t)‖ simulated, {name}")
        ax.axhline(cert["ultimate_bound"], color="#b2182b", lw=1.3,
                   label=f"ultimate bound (docs/model.md §2f), T = I ({cert['ultimate_bound']:.3g})")
        ax.axhline(cert["per_channel_bound_rss"], color="#b2182b", ls="--", lw=1.0,
                   label=f"same, per channel, RSS ({cert['per_channel_bound_rss']:.3g})")
        ax.axhline(cert["l1_peak_bound_norm"], color="#2b8c3e", ls="-.", lw=1.1,
                   label=f"peak-to-peak (ℓ1) bound ({cert['l1_peak_bound_norm']:.3g})")
        t_tr = cert["check"]["t_transient_s"]
        ax.axvspan(0, t_tr, color=C_BOUND, alpha=0.25, lw=0, label=f"transient (t < {t_tr:g} s)")
        ax.set_ylim(1e-3, 5 * cert["ultimate_bound"])
        ax.set_xlabel("time t [s]")
        if name == names[0]:
            ax.set_ylabel("‖E‖  (E mixes m, rad, m/s, rad/s, m s)")
        _legend_above(ax, ncol=1, fontsize=6.5)
    fig.suptitle("Attitude/altitude error ‖E(t)‖ against the ultimate bound (log scale)",
                 fontsize=9.5)
    return _save(fig, out, "fig_certificate")


def all_figures(runs, out: Path) -> dict[str, Path]:
    import json
    certs = {}
    cdir = Path(out).parent / "certificate"
    for p in cdir.glob("*.json"):
        certs[p.stem] = json.loads(p.read_text())
    figs = {}
    for name, fn in (("fig2", fig2), ("fig3", fig3), ("fig4", fig4), ("fig5", fig5),
                     ("fig6", fig6), ("fig7", fig7), ("windup", fig_windup)):
        figs[name] = fn(runs, Path(out))
    figs["certificate"] = fig_certificate(runs, Path(out), certs)
    return figs
