"""report.md and report.html of `osampc reproduce`.

Every number below is read from OUT/runs/NAME/summary.json, OUT/certificate/NAME.json or
OUT/poles.json (and the run timings from OUT/timings.json); nothing is typed in. The text says what the paper
shows (its words, no numbers of ours) and what we get (numbers from the files).
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
from pathlib import Path

from .results import load_certificates, load_poles, load_summaries

FIGURES = {
    "fig2": "fig2_altitude_payload", "fig3": "fig3_attitude_mission",
    "fig4": "fig4_position_mission", "fig5": "fig5_commands_mission",
    "fig6": "fig6_heavy_payload", "fig7": "fig7_3d_view", "windup": "fig_windup",
    "certificate": "fig_certificate",
}


def f(x, spec: str = ".3f", unit: str = "") -> str:
    """A number from a summary, formatted; missing/None/NaN as an em dash."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    s = format(x, spec)
    return f"{s} {unit}".rstrip() if unit else s


def get(d: dict, *path, default=None):
    for k in path:
        if isinstance(d, dict) and k in d:
            d = d[k]
        elif isinstance(d, list) and isinstance(k, int) and -len(d) <= k < len(d):
            d = d[k]
        else:
            return default
    return d


class Doc:
    """Blocks rendered to Markdown and to HTML from one source."""

    def __init__(self):
        self.blocks: list[tuple] = []

    def h(self, level: int, text: str):
        self.blocks.append(("h", level, text))

    def p(self, text: str):
        self.blocks.append(("p", text))

    def ul(self, items: list[str]):
        self.blocks.append(("ul", items))

    def table(self, header: list[str], rows: list[list[str]]):
        self.blocks.append(("table", header, rows))

    def fig(self, key: str, caption: str):
        self.blocks.append(("fig", key, caption))

    # --- rendering ---
    def markdown(self, fig_dir: str | None) -> str:
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "ul":
                out.append("\n".join(f"- {it}" for it in b[1]))
            elif b[0] == "table":
                hdr, rows = b[1], b[2]
                esc = lambda c: c.replace("|", "\\|")  # noqa: E731 (a pipe ends a cell)
                lines = ["| " + " | ".join(map(esc, hdr)) + " |", "|" + "---|" * len(hdr)]
                lines += ["| " + " | ".join(map(esc, r)) + " |" for r in rows]
                out.append("\n".join(lines))
            elif b[0] == "fig":
                name = FIGURES[b[1]]
                if fig_dir is None:
                    out.append(f"*{b[2]}* (figure `{name}.png`, written by `osampc reproduce`)")
                else:
                    out.append(f"![{b[2]}]({fig_dir}/{name}.png)\n\n*{b[2]}* "
                               f"([SVG]({fig_dir}/{name}.svg))")
        return "\n\n".join(out) + "\n"

    def html(self, fig_path: Path) -> str:
        body = []
        for b in self.blocks:
            if b[0] == "h":
                body.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                body.append(f"<p>{_inline(b[1])}</p>")
            elif b[0] == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in b[1]) + "</ul>")
            elif b[0] == "table":
                hdr = "".join(f"<th>{_inline(c)}</th>" for c in b[1])
                rows = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>"
                               for r in b[2])
                body.append(f"<table><thead><tr>{hdr}</tr></thead><tbody>{rows}</tbody></table>")
            elif b[0] == "fig":
                png = fig_path / f"{FIGURES[b[1]]}.png"
                if png.exists():
                    data = base64.b64encode(png.read_bytes()).decode("ascii")
                    body.append(f'<figure><img alt="{html.escape(b[2])}" '
                                f'src="data:image/png;base64,{data}"/>'
                                f"<figcaption>{_inline(b[2])}</figcaption></figure>")
                else:
                    body.append(f"<p><em>(figure {FIGURES[b[1]]} not generated)</em></p>")
        css = ("body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;"
               "padding:0 1rem;line-height:1.45;color:#222}table{border-collapse:collapse;"
               "margin:0.8rem 0}td,th{border:1px solid #bbb;padding:0.25rem 0.5rem;"
               "font-size:0.9rem}th{background:#f0f0f0}figure{margin:1rem 0}img{max-width:100%}"
               "figcaption{font-size:0.9rem;color:#444}code{background:#f4f4f4;padding:0 0.2rem}"
               ".warn{color:#a00;font-weight:bold}")
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                "<title>osampc: reproduction of the paper</title>"
                f"<style>{css}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def _inline(text: str) -> str:
    s = html.escape(text)
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
    s = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", s)
    s = re.sub(r"(?<![\w*])\*([^*]+)\*(?![\w*])", r"<em>\1</em>", s)
    return s


# --- the report --------------------------------------------------------------------------------

def _release(s: dict) -> dict:
    return get(s, "payload_releases", 0, default={}) or {}


def _sat(s: dict, k: str = "U1") -> dict:
    return get(s, "reproduction", "saturation", k, default={}) or {}


def _pole_set(pairs, spec: str = ".3f") -> str:
    """Poles stored as [re, im] pairs: a conjugate pair as "a ± bj", a real pole as "a"."""
    if not pairs:
        return "—"
    out = []
    for re_, im in pairs:
        if abs(im) <= 1e-9 * max(1.0, abs(re_)):
            out.append(f(re_, spec))
        elif im > 0:
            out.append(f"{f(re_, spec)} ± {f(im, spec)}j")
    return ", ".join(out)


def _slowest(pairs) -> list:
    """The pole of least magnitude (the conjugate with im >= 0) of [re, im] pairs."""
    return min(pairs, key=lambda z: (math.hypot(z[0], z[1]), -z[1])) if pairs else [math.nan, 0.0]


def _pct(x, spec: str = ".2f") -> str:
    return f(None if x is None else 100 * x, spec, "%")


def build(out: Path, timings: dict | None = None) -> Doc:
    S = load_summaries(out)
    C = load_certificates(out)
    P = load_poles(out)
    if timings is None:
        tp = Path(out) / "timings.json"
        timings = json.loads(tp.read_text()) if tp.exists() else {}
    d = Doc()
    f2, f2i = S["paper-fig2"], S["paper-fig2-integral"]
    mis, misf = S["paper-mission"], S["paper-mission-feasible"]
    f6, f6f = S["paper-fig6"], S["paper-fig6-feasible"]
    woff, won = S["windup-aw-off"], S["windup-aw-on"]

    d.h(1, "osampc — reproduction of the paper")
    d.p("Paper: *Robust Altitude Stabilization of VTOL-UAV for Payloads Delivery*, IEEE Access 7 "
        "(2019). Generated by `osampc reproduce`: every number below is read from the runs' "
        "`runs/NAME/summary.json`, `certificate/NAME.json` and `poles.json` in the output directory of "
        "`osampc reproduce --out DIR` (default `results/reproduce`); figures are in its `figures/` "
        "(PNG and SVG). "
        f"osampc {get(misf, 'osampc_version')}; simulation {f(timings.get('runs_s'), '.2f')} s, "
        f"figures {f(timings.get('figures_s'), '.2f')} s.")

    d.h(2, "At a glance")
    rows = []
    for name, s in S.items():
        r = _release(s)
        rows.append([f"`{name}`", get(s, "feasibility", "verdict", default="—"),
                     f(r.get("error_to_target_m"), "+.3f", "m"),
                     f(get(r, "delivered")),
                     f(s.get("z_settling_time_s"), ".2f", "s"),
                     f(_sat(s).get("time_at_bound_s"), ".2f", "s"),
                     f(get(s, "reproduction", "after_drop", "peak_abs_error_m"), ".3f", "m"),
                     f(get(s, "reproduction", "after_drop", "overshoot_above_target_m"), "+.3f", "m")])
    d.table(["run", "feasibility", "z − target at the drop", "delivered (±tolerance)",
             "z settling time (last leg)", "U1 at a bound", "peak |z − z_ref| after the drop",
             "max z − target after the drop"], rows)

    # ---------------- Fig. 2
    rep = f2["reproduction"]
    ana, ss = rep["analytic_steady_state"], rep["steady_state_before_drop"]
    ssi = get(f2i, "reproduction", "steady_state_before_drop", default={})
    d.h(2, "Fig. 2 — payload without and with integral action")
    d.p("**Paper:** take-off to 4 m with an unknown 6 N payload, dropped at 8 s, law (8) without "
        "integral action: a visible steady-state error until the drop (\"the payload is "
        "delivered in the wrong position\"), then convergence to the reference.")
    d.p(f"**We get:** the same. With the payload the altitude settles "
        f"{f(-ss['mean_m'], '.3f')} m below the filtered reference (mean over "
        f"t ∈ [{f(ss['window_s'][0], 'g')}, {f(ss['window_s'][1], 'g')}) s); the analytic value "
        f"e_ss = {ana['formula']} gives {f(ana['e_ss_m'], '+.4f')} m "
        f"(h = {f(ana['h'], 'g')} s, b = {f(ana['b'], '.5f')}, k = {f(ana['k'], '.6f')}). "
        f"They differ by {f(100 * rep['steady_state_relative_difference'], '.3f')} % "
        "(the issue asks for less than 2 %). At the drop z is "
        f"{f(_release(f2).get('error_to_target_m'), '+.3f')} m from the 4 m target. With integral "
        f"action (right) the error before the drop is {f(get(ssi, 'mean_m'), '+.5f')} m, but the "
        f"drop costs a peak of {f(get(f2i, 'reproduction', 'after_drop', 'peak_abs_error_m'), '.3f')} m.")
    d.table(["", "value"], [
        ["steady-state error, simulated (mean)", f(ss["mean_m"], "+.4f", "m")],
        ["steady-state error, simulated (last sample before the drop)", f(ss["last_m"], "+.4f", "m")],
        ["steady-state error, analytic", f(ana["e_ss_m"], "+.4f", "m")],
        ["relative difference", f(100 * rep["steady_state_relative_difference"], ".3f", "%")],
        ["z settling time (2 %, last leg), without / with integral",
         f"{f(f2.get('z_settling_time_s'), '.2f', 's')} / {f(f2i.get('z_settling_time_s'), '.2f', 's')}"],
        ["peak |z − z_ref| after the drop, without / with integral",
         f"{f(get(rep, 'after_drop', 'peak_abs_error_m'), '.3f', 'm')} / "
         f"{f(get(f2i, 'reproduction', 'after_drop', 'peak_abs_error_m'), '.3f', 'm')}"],
    ])
    d.fig("fig2", "Fig. 2: altitude z (solid) and its filtered reference (dashed); left law 2a "
          "with the analytic steady state, right law 2b (scenarios paper-fig2, paper-fig2-integral).")

    # ---------------- mission
    te = misf["tracking_error"]
    d.h(2, "Fig. 3 and 4 — the mission: attitude and position")
    d.p("**Paper:** from the origin to (−1, −1, 4), hover at (0, 0, 4), drop the 6 N payload at "
        "20 s, return to (0, 0, 0.5), with the wind of eq. 21, noise σ² = 0.01 and the bounds of "
        "eq. 22; attitude \"close to the desired references\" (Fig. 3) and \"good tracking "
        "performances\" (Fig. 4).")
    fmis = get(mis, "feasibility", "checks", default=[])
    d.p(f"**We get:** as stated, the mission is **{get(mis, 'feasibility', 'verdict')}**: "
        + " ".join(c["message"] + "." for c in fmis if not c["ok"])
        + f" In the run (orange in Fig. 4) the vehicle climbs while the upward part of the gust "
        f"model helps, then sinks to the ground under the payload and the downward gust (deepest "
        f"error {f(get(mis, 'reproduction', 'loaded', 'min_error_to_reference_m'), '+.2f')} m, at "
        f"t = {f(get(mis, 'reproduction', 'loaded', 't_min_error_s'), '.2f')} s) and "
        f"sits there with U1 at its bound for "
        f"{f(_sat(mis).get('longest_at_upper_s'), '.2f')} s without a break, until the gust "
        f"turns upward; at the drop it is {f(_release(mis).get('error_to_target_m'), '+.3f')} m "
        f"from the target (delivered: {f(_release(mis).get('delivered'))}). The feasible variant "
        f"(U1_max = {f(get(misf, 'reproduction', 'scenario_numbers', 'U1_max_N'), 'g')} N, blue) "
        f"delivers with {f(_release(misf).get('error_to_target_m'), '+.3f')} m; its tracking "
        "errors over the whole run:")
    d.table(["axis", "RMSE", "max |error|"],
            [[a, f(te[a]["rmse"], ".4f", "m" if a in "xyz" else "rad"),
              f(te[a]["max_abs"], ".4f", "m" if a in "xyz" else "rad")]
             for a in ("x", "y", "z", "phi", "theta", "psi")])
    d.p("The roll and pitch references come from the position loop every tick, so they carry "
        "the position and velocity noise (dashed, Fig. 3); after the drop the thrust and hence "
        "F/M halve and the noise gain of eq. 17 doubles, which is why they get noisier then. "
        "The paper's Fig. 3 shows smooth references; with σ² = 0.01 on the positions they cannot "
        "be smooth unless they are filtered.")
    d.fig("fig3", "Fig. 3: roll, pitch, yaw (solid) and references (dashed), paper-mission-feasible.")
    d.fig("fig4", "Fig. 4: x, y, z and references; blue the feasible variant, orange the mission "
          f"as stated (U1_max = {f(get(mis, 'reproduction', 'scenario_numbers', 'U1_max_N'), 'g')} N).")

    # ---------------- Fig. 5
    nz = get(misf, "reproduction", "noise_command_std", default={})
    d.h(2, "Fig. 5 — the commands and their bounds")
    d.p("**Paper:** \"all control signals are within the saturation limits\".")
    rows = []
    for k in ("U1", "U2", "U3", "U4"):
        rows.append([k, f"[{f(_sat(misf, k).get('bounds', [None])[0], 'g')}, "
                        f"{f(_sat(misf, k).get('bounds', [None, None])[1], 'g')}]",
                     f(_sat(misf, k).get("time_at_bound_s"), ".2f", "s"),
                     f(100 * _sat(misf, k).get("fraction", math.nan), ".1f", "%"),
                     f(_sat(mis, k).get("time_at_bound_s"), ".2f", "s"),
                     f(get(nz, k, "std"), ".3f"), f(get(nz, k, "measured_std_free"), ".3f")])
    d.table(["command", "bounds (feasible run)", "time at a bound, feasible",
             "fraction, feasible", "time at a bound, as stated",
             "noise std at hover, analytic", "std of the free command, simulated"], rows)
    d.p(f"**We get:** the commands are within their bounds by construction (the QP of eq. 22), "
        f"but they are *at* them often. U1 of the feasible run is at a bound for "
        f"{f(_sat(misf).get('time_at_bound_s'), '.2f')} s, mostly while the wind pushes down "
        f"around t = 10 s. U4 is at ±{f(_sat(misf, 'U4').get('bounds', [0, None])[1], 'g')} N m "
        f"{f(100 * _sat(misf, 'U4').get('fraction', math.nan), '.1f')} % of the time: the yaw law "
        f"turns the angle and rate noise (σ = "
        f"{f(get(misf, 'reproduction', 'scenario_numbers', 'noise_sigma', 6), 'g')} rad and "
        f"{f(get(misf, 'reproduction', 'scenario_numbers', 'noise_sigma', 9), 'g')} rad/s) into a command with a standard deviation of "
        f"{f(get(nz, 'U4', 'std'), '.3f')} N m (analytic, (k/b)·√(σ² + h²σ_rate²); simulated "
        f"{f(get(nz, 'U4', 'measured_std_free'), '.3f')} N m), "
        f"{f(get(nz, 'U4', 'std_over_bound'), '.2f')} times its bound. The paper's claim does not "
        "hold with its own noise level.")
    d.fig("fig5", "Fig. 5: U1–U4 (thin: per tick; black: 0.25 s running mean) with the region "
          "outside the bounds shaded; the second panel is U1 of the mission as stated.")

    # ---------------- Fig. 6
    r6 = f6["reproduction"]
    d.h(2, "Fig. 6 — 8 N payload, U1_max = 11.8 N")
    d.p("**Paper:** with the payload raised to 8 N and U1_max = 11.8 N the vehicle \"was able to "
        "track the desired reference trajectory\" and the thrust \"lies inside the saturation "
        "limits\".")
    d.p(f"**We get:** it cannot. Hovering with the payload needs M g + L = "
        f"{f(r6['scenario_numbers']['hover_loaded_N'], '.2f')} N, "
        f"{f(-r6['scenario_numbers']['margin_N'], '.2f')} N more than U1_max = "
        f"{f(r6['scenario_numbers']['U1_max_N'], 'g')} N. The vehicle never leaves the ground "
        f"(minimum altitude {f(f6.get('min_altitude_m'), '.3f')} m; z − target at the drop "
        f"{f(_release(f6).get('error_to_target_m'), '+.3f')} m), U1 sits at its bound for "
        f"{f(_sat(f6).get('longest_at_upper_s'), '.2f')} s without a break; after the drop it "
        f"climbs with the thrust at its bound and overshoots to "
        f"{f(get(r6, 'after_drop', 'z_max_m'), '.2f')} m "
        f"({f(get(r6, 'after_drop', 'overshoot_above_target_m'), '+.2f')} m above the target). "
        f"The feasible variant (U1_max = {f(get(f6f, 'reproduction', 'scenario_numbers', 'U1_max_N'), 'g')} N, "
        "derived from paper-fig6 in `osampc.reproduce.runner`, the next round bound above the "
        "worst case with the wind) delivers with "
        f"{f(_release(f6f).get('error_to_target_m'), '+.3f')} m.")
    d.fig("fig6", f"Fig. 6: altitude and thrust with the {f(r6['scenario_numbers']['L_N'], 'g')} N "
          f"payload; orange as stated (U1_max = {f(r6['scenario_numbers']['U1_max_N'], 'g')} N), "
          "blue the feasible variant.")

    # ---------------- Fig. 7
    st = get(misf, "reproduction", "state_at_15s", default={})
    d.h(2, "Fig. 7 — 3D view at t = 15 s")
    d.p("**Paper:** position, altitude and attitude of the vehicle at t = 15 s, hovering before "
        "the drop (Corke's plot function).")
    d.p(f"**We get:** at t = {f(st.get('t'), 'g')} s the vehicle of the feasible mission is at "
        f"({f(st.get('x'), '+.3f')}, {f(st.get('y'), '+.3f')}, {f(st.get('z'), '.3f')}) m with "
        f"φ = {f(st.get('phi'), '+.4f')}, θ = {f(st.get('theta'), '+.4f')}, "
        f"ψ = {f(st.get('psi'), '+.4f')} rad, carrying {f(st.get('payload'), 'g')} N. In the "
        "mission as stated it is on the ground at that time (Fig. 4).")
    d.fig("fig7", "Fig. 7: path of paper-mission-feasible and the vehicle (arms, rotors, payload) "
          "at t = 15 s; right a close-up.")

    # ---------------- windup
    rwo, rwn = woff["reproduction"], won["reproduction"]
    d.h(2, "Integral windup — anti-windup off against on")
    d.p(f"Scenarios `windup-aw-off` and `windup-aw-on` (numbers and their origin in the files): "
        f"the paper's vehicle, gains and 6 N payload, U1_max = "
        f"{f(rwo['scenario_numbers']['U1_max_N'], 'g')} N, just "
        f"{f(rwo['scenario_numbers']['margin_N'], '.2f')} N above the loaded hover thrust "
        f"{f(rwo['scenario_numbers']['hover_loaded_N'], '.2f')} N, drop at "
        f"{f(rwo['scenario_numbers']['release_time_s'], 'g')} s, no wind, no noise. The paper's "
        "law 2b has no anti-windup.")
    d.table(["", "anti-windup off (paper)", "anti-windup on (ours)"], [
        ["U1 at its upper bound in all", f(_sat(woff).get("time_at_upper_s"), ".2f", "s"),
         f(_sat(won).get("time_at_upper_s"), ".2f", "s")],
        ["longest stretch at the upper bound", f(_sat(woff).get("longest_at_upper_s"), ".2f", "s"),
         f(_sat(won).get("longest_at_upper_s"), ".2f", "s")],
        ["z − target at the drop", f(_release(woff).get("error_to_target_m"), "+.3f", "m"),
         f(_release(won).get("error_to_target_m"), "+.3f", "m")],
        ["highest z after the drop", f(get(rwo, "after_drop", "z_max_m"), ".2f", "m"),
         f(get(rwn, "after_drop", "z_max_m"), ".2f", "m")],
        ["peak |z − z_ref| after the drop", f(get(rwo, "after_drop", "peak_abs_error_m"), ".2f", "m"),
         f(get(rwn, "after_drop", "peak_abs_error_m"), ".2f", "m")],
        ["minimum altitude", f(woff.get("min_altitude_m"), ".3f", "m"),
         f(won.get("min_altitude_m"), ".3f", "m")],
    ])
    d.p("Without anti-windup the integral grows while U1 is held at its bound during the climb; "
        "the vehicle overshoots with the payload, the thrust then drops to its lower bound, the "
        "vehicle falls back to the ground, winds up again, and when the 6 N vanish the stored "
        "integral throws it far above the target before it falls again. Conditional "
        "integration (decisions.md) freezes e_z0 while U1 is held and avoids all of it.")
    d.fig("windup", "Integral windup: altitude, thrust and the integral state e_z0 with "
          "anti-windup off (orange) and on (blue).")

    # ---------------- certificate
    d.h(2, "Stability certificate (SPEC §2f) and the simulated error")
    for name in ("paper-mission-feasible", "paper-fig2"):
        c = C.get(name)
        if c is None:
            continue
        ws, ck = c["whole_system"], c["check"]
        d.h(3, f"`{name}`")
        rows = []
        for ch in c["channels"]:
            gam = "; ".join(f"{k} {f(v, '.3g')}" for k, v in ch["gamma"].items())
            rows.append([ch["name"], f(ch["h"], "g", "s"), f(ch["k"], ".4f"),
                         "2b" if ch["integral"] else "2a", gam, f(ch["gamma_max"], ".3g"),
                         f(ch["delta_max"], ".3g"), f(ch["delta_dot_max"], ".3g"),
                         f(ch["w_max"], ".3g"), f(ch["lyapunov"]["bound"], ".3g"),
                         ", ".join(f(x, ".3g") for x in ch["l1_bound"])])
        d.table(["channel", "h", "k", "law", "γ contributions", "γ_max", "δ_max", "δ̇_max",
                 "w_max", "Lyapunov bound (block)", "peak bound per state"], rows)
        d.table(["", "value"], [
            ["Λ Hurwitz (max real part of its eigenvalues)",
             f"{f(ws['hurwitz'])} ({f(max(e[0] for e in ws['eigenvalues_Lambda']), '.4g')})"],
            ["λ_min(S), λ_max(S) (T = I)", f"{f(ws['lambda_min_S'], '.4g')}, {f(ws['lambda_max_S'], '.4g')}"],
            ["Lyapunov residual max|ΛᵀS + SΛ + T|", f(ws["lyapunov_residual"], ".2e")],
            ["γ_max = ‖u_max‖ (‖B‖ = 1)", f(c["gamma_max_norm"], ".4g")],
            ["θ, ν, ϑ", f"{f(ws['theta'], 'g')}, {f(ws['nu'], '.4g')}, {f(ws['vartheta'], '.4g')}"],
            ["ultimate bound sqrt(ϑ / (λ_min(S) ν))", f(c["ultimate_bound"], ".4g")],
            ["same bound channel by channel, root-sum-square", f(c["per_channel_bound_rss"], ".4g")],
            ["peak-to-peak (ℓ1) bound of the same linear system", f(c["l1_peak_bound_norm"], ".4g")],
            [f"max ‖E(t)‖ simulated, t ≥ {f(ck['t_transient_s'], 'g')} s (at t = "
             f"{f(ck['t_of_max_s'], 'g')} s)", f(ck["max_norm_E_after_transient"], ".4g")],
            ["inside the ultimate bound", f(ck["inside"])],
            ["bound / max ‖E‖", f(ck["ratio_bound_over_max"], ".4g")],
        ])
    c = C.get("paper-mission-feasible", {})
    d.p(f"The simulated error stays inside the bound, by a factor of "
        f"{f(get(c, 'check', 'ratio_bound_over_max'), '.3g')} in the mission: the SPEC §2f bound "
        "is valid but very conservative. Three things make it so: T = I ignores that e and ė "
        f"have different scales (λ_max(S)/λ_min(S) = "
        f"{f(get(c, 'whole_system', 'lambda_max_S', default=math.nan) / get(c, 'whole_system', 'lambda_min_S', default=math.nan), '.3g')}), "
        "one λ over the whole block-diagonal Λ mixes the slow altitude channel with the fast "
        "attitude ones, and the worst case puts 3σ of noise on every signal at once. The "
        "peak-to-peak bound of the same linear system (an exact worst case, not a Lyapunov "
        f"estimate) is {f(get(c, 'l1_peak_bound_norm'), '.3g')}. The bound holds for the "
        "unsaturated loop: while U is at a bound (take-off, the gusts, and U4 under the noise) "
        "the certificate does not apply, and the check starts after the transient.")
    d.ul(c.get("notes", []))
    d.fig("certificate", "‖E(t)‖ of the attitude/altitude loop against the ultimate bound "
          "(log scale).")

    # ---------------- closed-loop poles
    chans = {c["key"]: c for c in P["channels"]}
    psum = P["summary"]
    rates = P["rates_hz"]
    posx, pitch = chans["position_x"], chans["pitch"]
    att_by_rate = psum["attitude_rel_diff_by_rate"]
    slow = psum["position_slow_pair"]
    d.h(2, "Closed-loop poles: the design against the simulated loop")
    hp = P["hover_position"]
    d.p(f"The laws of SPEC §2a–2c are continuous-time. Here the paper's controller (the "
        f"`[controller]` of `{Path(P['scenario']).name}`) is linearised about hover at "
        f"({f(hp[0], 'g')}, {f(hp[1], 'g')}, {f(hp[2], 'g')}) m in the simulated loop (plant "
        "\"paper\" + the C controller, `osampc.linearise`): the loop is settled for "
        f"{f(P['settle_s'], 'g')} s, then the one-tick map is differentiated by central "
        f"differences (step {f(P['eps'], 'g')}, the whole controller struct and the plant state "
        "restored around each perturbation) and each channel's continuous poles are "
        "log(eig)/dt of its sub-block. *SPEC, R = 0* are the poles the SPEC states; *law* "
        "those the law implies with the paper's R (the R = 0 law scaled by k = q b²/(q b² + r); "
        "for the position, law 2c closed around the attitude loop, whose characteristic "
        "polynomial is s⁴ + β s³ + α s² + g α κ h_p s + g α κ with α = 2k/h², β = 2k/h of the "
        "pitch law and κ = q_p b_p/(q_p b_p² + r_p), b_p = (h_p²/2) g); Δ is the largest relative "
        "distance |p − p_law|/|p_law| of a simulated pole to the law's.")
    hdr = ["channel", "states", "SPEC, R = 0", "law with the paper's R", "k"]
    for hz in rates:
        hdr += [f"simulated, {f(hz, 'g')} Hz", f"Δ at {f(hz, 'g')} Hz"]
    rows = []
    for c in P["channels"]:
        row = [c["name"], ", ".join(c["states"]), _pole_set(c["spec_R0"]),
               _pole_set(c["law_poles"]), f(c["k"], ".5f")
               + (f" (κ = {f(c['kappa'], '.5f')})" if "kappa" in c else "")]
        for sim in c["simulated"]:
            row += [_pole_set(sim["poles"]), _pct(sim["rel_diff_to_law"])]
        rows.append(row)
    d.table(hdr, rows)
    a_lo, a_hi = att_by_rate[0], att_by_rate[-1]
    sim_slow = [_slowest(sim["poles"]) for sim in posx["simulated"]]
    d.p(f"**Sampling.** At {f(a_lo['rate_hz'], 'g')} Hz (the paper's rate) the sampled "
        f"attitude loop is {_pct(a_lo['max_rel_diff_to_law'])} off the continuous design "
        f"(largest over roll, pitch and yaw), at {f(a_hi['rate_hz'], 'g')} Hz "
        f"{_pct(a_hi['max_rel_diff_to_law'])}: a sampled loop's poles move by O(|s| T) from the "
        "continuous ones, which is why the pole tests linearise at 1 kHz. The paper's R moves "
        f"the law's poles from the SPEC's R = 0 ones by {_pct(pitch['law_rel_diff_to_spec_R0'])} "
        f"in roll and pitch, {_pct(chans['yaw']['law_rel_diff_to_spec_R0'])} in yaw, "
        f"{_pct(chans['altitude_2a']['law_rel_diff_to_spec_R0'])} in law 2a and "
        f"{_pct(chans['altitude_2b']['law_rel_diff_to_spec_R0'])} in law 2b (r_z = "
        f"{f(chans['altitude_2b']['r'], 'g')} against the r_z → 0 roots).")
    d.p(f"**Time-scale separation.** The position pair of the cascade is "
        f"{_pole_set([slow])}, {_pct(psum['position_pair_offset_to_spec_R0'])} off "
        f"−(1 ± j)/h_p = {_pole_set(posx['spec_R0'])} (h_p = {f(posx['h'], 'g')} s), because "
        f"the attitude loop is only {f(psum['time_scale_ratio'], '.3g')}× faster "
        f"(|−(1 ± j)/h| / |−(1 ± j)/h_p| = h_p/h with h = {f(posx['h_attitude'], 'g')} s): the "
        "paper designs eq. 15–17 as if the attitude followed its reference at once. The "
        "simulated loop has that pair too: "
        + ", ".join(f"{_pole_set([z])} at {f(sim['rate_hz'], 'g')} Hz"
                    for z, sim in zip(sim_slow, posx["simulated"])) + ".")

    # ---------------- where the paper cannot be right
    d.h(2, "Where the paper cannot be right")
    sm, s6 = mis["reproduction"]["scenario_numbers"], f6["reproduction"]["scenario_numbers"]
    d.ul([
        f"**Thrust bound below the hover thrust.** With the {f(sm['L_N'], 'g')} N payload the weight is M g + L = "
        f"{f(sm['hover_loaded_N'], '.2f')} N, yet U1_max = {f(sm['U1_max_N'], 'g')} N (the paper "
        f"even writes F_max ≥ 12.376 N and then bounds U1 by 12 N); with {f(s6['L_N'], 'g')} N it is "
        f"{f(s6['hover_loaded_N'], '.2f')} N against {f(s6['U1_max_N'], 'g')} N. No hover exists; "
        "`osampc check` says so before the run, and the runs above show the vehicle sinking to the "
        "ground beside the feasible variants (paper-mission-feasible, paper-fig6-feasible).",
        f"**Windup.** Law 2b integrates without limit while U1 is saturated; after the drop the "
        f"stored integral throws the vehicle to {f(get(rwo, 'after_drop', 'z_max_m'), '.1f')} m "
        f"(anti-windup on: {f(get(rwn, 'after_drop', 'z_max_m'), '.2f')} m).",
        f"**Time-scale separation.** The position law (eq. 15–17) treats the attitude as "
        f"instantaneous, but the attitude loop is only {f(psum['time_scale_ratio'], '.3g')}× "
        f"faster than the position loop: closed around it the position poles are "
        f"{_pole_set([slow])}, {_pct(psum['position_pair_offset_to_spec_R0'])} off the "
        f"−(1 ± j)/h_p = {_pole_set(posx['spec_R0'])} the design promises (simulated loop: "
        f"{_pole_set([sim_slow[0]])} at {f(posx['simulated'][0]['rate_hz'], 'g')} Hz).",
        "**Eq. 12** puts −(2/h²)γ into the error dynamics; derived from eq. 9 with R = 0 an "
        "unmodelled acceleration enters ë with gain 1 (B_h = [0; I4]) and a measurement noise "
        "with −(2/h²) on δ and −(2/h) on δ̇; the paper's B_h = [0; −(2/h²) I4] mixes the two.",
        "**Eq. 17** drops the factor h²/2 in front of Z̈_3,ref, and writes T for the thrust F.",
        "**Eq. 18** weights r_z F instead of r_z F²; eq. 19 is the minimiser of the r_z F² "
        "version, not of eq. 18 as printed.",
        "**Mixer matrix, row 3**: its sign is opposite to eq. 3 (U3 = α(ω3² − ω1²)); we follow eq. 3.",
        f"**Fig. 5: \"all control signals are within the saturation limits\".** With the paper's "
        f"own noise the yaw command's noise alone is {f(get(nz, 'U4', 'std_over_bound'), '.2f')} "
        f"times its bound; U4 is at a bound {f(100 * _sat(misf, 'U4').get('fraction', math.nan), '.1f')} % "
        "of the time.",
        "**Fig. 3's smooth references**: φ_ref and θ_ref come from the position loop (eq. 17) fed "
        "with noisy positions and velocities, so they are as noisy as Fig. 3 here shows.",
        f"**The steady-state error of Fig. 2** is not only L/M: with R ≠ 0 the law leaves "
        f"(1 − k) g uncompensated, k = {f(ana['k'], '.5f')}; that is why the altitude at the end "
        f"of Fig. 2 is {f(get(f2, 'final_position', 2), '.4f')} m and not the target "
        f"{f(_release(f2).get('z_target'), 'g')} m (also visible in the certificate figure).",
        "**Naming**: the paper calls φ pitch and θ roll; its equations are those of the standard "
        "naming (φ roll about x), which we use.",
        "**The mission's leg times** are not given; ours are the `[[setpoints]]` of the "
        "scenario files.",
    ])
    d.h(2, "What we changed and why")
    d.ul([
        "Feasible variants beside the infeasible runs: U1_max raised ("
        f"{f(misf['reproduction']['scenario_numbers']['U1_max_N'], 'g')} N for the mission, "
        f"{f(f6f['reproduction']['scenario_numbers']['U1_max_N'], 'g')} N for Fig. 6) with ω_max "
        "consistent with it. The model is not bent: the as-stated "
        "runs are shown as they come out.",
        "Anti-windup (conditional integration) on in every run except `windup-aw-off`.",
        "The stability certificate uses SPEC's B_h = [0; I4] and the loop gain k that R leaves "
        "(k = 1 is SPEC's Λ(h)); T = I, θ = 1/2.",
        "Z̈_ref kept in law 2a (the paper leaves it out), the h²/2 restored in eq. 17.",
    ])
    return d


def write_report(out: str | Path, timings: dict | None = None, docs: str | Path | None = None) -> dict:
    out = Path(out)
    if timings is not None:
        (out / "timings.json").write_text(json.dumps(timings, indent=2) + "\n")
    doc = build(out, timings)
    md = out / "report.md"
    md.write_text(doc.markdown("figures"), encoding="utf-8")
    h = out / "report.html"
    h.write_text(doc.html(out / "figures"), encoding="utf-8")
    paths = {"md": md, "html": h}
    if docs is not None:
        docs = Path(docs)
        text = ("<!-- Generated by `osampc reproduce --docs " + str(docs) + "`: do not edit by "
                "hand; every number is read from the runs' summary.json, certificate/NAME.json "
                "and poles.json. The figures are written by `osampc reproduce` (or `make demo`) "
                "to results/reproduce/figures/. -->\n\n"
                + doc.markdown(None))
        docs.parent.mkdir(parents=True, exist_ok=True)
        docs.write_text(text, encoding="utf-8")
        paths["docs"] = docs
    return paths
