"""report.md and report.html of `osampc reproduce`.

Every number is read from OUT/runs/NAME/summary.json, OUT/certificate/NAME.json or
OUT/poles.json (and the run timings from OUT/timings.json); nothing is typed in. The prose is
templates/report.md.j2: it says what the paper shows (its words, no numbers of ours) and what
we get (numbers from the files); every comparison word of ours ("the same", "inside",
"cannot", "above", ...) is chosen by a test on those numbers in context() below.
report.html is the same Markdown rendered by markdown-it, with the figures inlined.
"""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

from markdown_it import MarkdownIt

from ..prose import num, render
from .results import load_certificates, load_poles, load_summaries

FIGURES = {
    "fig2": "fig2_altitude_payload", "fig3": "fig3_attitude_mission",
    "fig4": "fig4_position_mission", "fig5": "fig5_commands_mission",
    "fig6": "fig6_heavy_payload", "fig7": "fig7_3d_view", "windup": "fig_windup",
    "certificate": "fig_certificate",
}


def f(x, spec: str = ".3f", unit: str = "") -> str:
    """A number from a summary, formatted; missing/None/NaN as an em dash."""
    return num(x, spec, unit)


def get(d: dict, *path, default=None):
    for k in path:
        if isinstance(d, dict) and k in d:
            d = d[k]
        elif isinstance(d, list) and isinstance(k, int) and -len(d) <= k < len(d):
            d = d[k]
        else:
            return default
    return d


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


GROUND_M = 0.01        # an altitude below this is "on the ground" (the plant's ground is z = 0)
CONSERVATIVE = 10.0    # bound / max ||E|| above this: "very conservative"; above 2: "conservative"
SAME_RELATIVE = 0.02   # the tolerance of the analytic steady-state error


def md_table(header: list[str], rows: list[list[str]]) -> str:
    esc = lambda c: c.replace("|", "\\|")  # noqa: E731 (a pipe ends a cell)
    lines = ["| " + " | ".join(map(esc, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(esc, r)) + " |" for r in rows]
    return "\n".join(lines)


def tables(S: dict, C: dict, P: dict) -> dict[str, str]:
    """The report's tables (Markdown), numbers formatted."""
    f2, f2i = S["paper-fig2"], S["paper-fig2-integral"]
    mis, misf = S["paper-mission"], S["paper-mission-feasible"]
    woff, won = S["windup-aw-off"], S["windup-aw-on"]
    T = {}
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
    T["glance"] = md_table(["run", "feasibility", "z − target at the drop", "delivered (±tolerance)",
                            "z settling time (last leg)", "U1 at a bound",
                            "peak |z − z_ref| after the drop", "max z − target after the drop"], rows)
    rep = f2["reproduction"]
    ana, ss = rep["analytic_steady_state"], rep["steady_state_before_drop"]
    T["fig2"] = md_table(["", "value"], [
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
    te = misf["tracking_error"]
    T["mission"] = md_table(["axis", "RMSE", "max |error|"],
                            [[a, f(te[a]["rmse"], ".4f", "m" if a in "xyz" else "rad"),
                              f(te[a]["max_abs"], ".4f", "m" if a in "xyz" else "rad")]
                             for a in ("x", "y", "z", "phi", "theta", "psi")])
    nz = get(misf, "reproduction", "noise_command_std", default={})
    rows = []
    for k in ("U1", "U2", "U3", "U4"):
        rows.append([k, f"[{f(_sat(misf, k).get('bounds', [None])[0], 'g')}, "
                        f"{f(_sat(misf, k).get('bounds', [None, None])[1], 'g')}]",
                     f(_sat(misf, k).get("time_at_bound_s"), ".2f", "s"),
                     f(100 * _sat(misf, k).get("fraction", math.nan), ".1f", "%"),
                     f(_sat(mis, k).get("time_at_bound_s"), ".2f", "s"),
                     f(get(nz, k, "std"), ".3f"), f(get(nz, k, "measured_std_free"), ".3f")])
    T["fig5"] = md_table(["command", "bounds (feasible run)", "time at a bound, feasible",
                          "fraction, feasible", "time at a bound, as stated",
                          "noise std at hover, analytic", "std of the free command, simulated"], rows)
    rwo, rwn = woff["reproduction"], won["reproduction"]
    T["windup"] = md_table(["", "anti-windup off (paper)", "anti-windup on (ours)"], [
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
    T["certificate"] = {}
    for name in ("paper-mission-feasible", "paper-fig2"):
        c = C.get(name)
        if c is None:
            continue
        ws, ck = c["whole_system"], c["check"]
        rows = []
        for ch in c["channels"]:
            gam = "; ".join(f"{k} {f(v, '.3g')}" for k, v in ch["gamma"].items())
            rows.append([ch["name"], f(ch["h"], "g", "s"), f(ch["k"], ".4f"),
                         "2b" if ch["integral"] else "2a", gam, f(ch["gamma_max"], ".3g"),
                         f(ch["delta_max"], ".3g"), f(ch["delta_dot_max"], ".3g"),
                         f(ch["w_max"], ".3g"), f(ch["lyapunov"]["bound"], ".3g"),
                         ", ".join(f(x, ".3g") for x in ch["l1_bound"])])
        channels = md_table(["channel", "h", "k", "law", "γ contributions", "γ_max", "δ_max",
                             "δ̇_max", "w_max", "Lyapunov bound (block)", "peak bound per state"], rows)
        whole = md_table(["", "value"], [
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
        T["certificate"][name] = channels + "\n\n" + whole
    hdr = ["channel", "states", "model.md, R = 0", "law with the paper's R", "k"]
    for hz in P["rates_hz"]:
        hdr += [f"simulated, {f(hz, 'g')} Hz", f"Δ at {f(hz, 'g')} Hz"]
    rows = []
    for c in P["channels"]:
        row = [c["name"], ", ".join(c["states"]), _pole_set(c["spec_R0"]),
               _pole_set(c["law_poles"]), f(c["k"], ".5f")
               + (f" (κ = {f(c['kappa'], '.5f')})" if "kappa" in c else "")]
        for sim in c["simulated"]:
            row += [_pole_set(sim["poles"]), _pct(sim["rel_diff_to_law"])]
        rows.append(row)
    T["poles"] = md_table(hdr, rows)
    return T


def context(out: Path, timings: dict | None = None) -> dict:
    """Everything templates/report.md.j2 needs: the files' contents, the tables, and the
    comparison words, each decided here from the numbers."""
    S = load_summaries(out)
    C = load_certificates(out)
    P = load_poles(out)
    if timings is None:
        tp = Path(out) / "timings.json"
        timings = json.loads(tp.read_text()) if tp.exists() else {}
    f2, misf, mis = S["paper-fig2"], S["paper-mission-feasible"], S["paper-mission"]
    f6, f6f = S["paper-fig6"], S["paper-fig6-feasible"]
    woff, won = S["windup-aw-off"], S["windup-aw-on"]
    rep2 = f2["reproduction"]
    cert = C.get("paper-mission-feasible", {})
    ratio = get(cert, "check", "ratio_bound_over_max", default=math.nan)
    nz = get(misf, "reproduction", "noise_command_std", default={})
    chans = {c["key"]: c for c in P["channels"]}
    sm6 = f6["reproduction"]["scenario_numbers"]
    smm = mis["reproduction"]["scenario_numbers"]
    hover_empty = smm["Mg_N"]
    words = {
        # Fig. 2: the paper shows a steady-state error until the drop; ours is that of the
        # analytic formula within the 2 %, and the payload is not delivered
        "fig2_same": (rep2["steady_state_relative_difference"] <= SAME_RELATIVE
                      and not _release(f2).get("delivered", False)),
        "fig2_side": "below" if rep2["steady_state_before_drop"]["mean_m"] < 0 else "above",
        "mis_grounded": get(mis, "min_altitude_m", default=math.inf) < GROUND_M,
        "misf_delivered": bool(_release(misf).get("delivered")),
        "f6f_delivered": bool(_release(f6f).get("delivered")),
        # the thrust after the drop against before it, at hover: F/M falls, eq. 17's gain grows
        "thrust_ratio_after_drop": hover_empty / smm["hover_loaded_N"],
        # Fig. 5's claim "within the saturation limits": the commands are never at a bound
        "fig5_at_bound": max(_sat(misf, k).get("fraction", 0.0) for k in ("U1", "U2", "U3", "U4")) > 0,
        "u4_noise_over_bound": get(nz, "U4", "std_over_bound", default=math.nan),
        "fig6_can_hover": sm6["margin_N"] >= 0,
        "fig6_grounded": get(f6, "min_altitude_m", default=math.inf) < GROUND_M,
        "fig6_overshoot_side": ("above" if get(f6, "reproduction", "after_drop",
                                               "overshoot_above_target_m", default=0) > 0
                                else "below"),
        "mission_hover_infeasible": smm["margin_N"] < 0,
        "fig6_hover_infeasible": sm6["margin_N"] < 0,
        "mis_z_at_15": get(mis, "reproduction", "state_at_15s", "z", default=math.nan),
        "mis_on_ground_at_15": get(mis, "reproduction", "state_at_15s", "z",
                                   default=math.inf) < GROUND_M,
        "windup_ratio": (get(woff, "reproduction", "after_drop", "overshoot_above_target_m",
                             default=math.nan)
                         / get(won, "reproduction", "after_drop", "overshoot_above_target_m",
                               default=math.nan)),
        "cert_inside": bool(get(cert, "check", "inside", default=False)),
        "cert_quality": ("very conservative" if ratio > CONSERVATIVE
                         else "conservative" if ratio > 2 else "close to the simulated error"),
        "lambda_spread": (get(cert, "whole_system", "lambda_max_S", default=math.nan)
                          / get(cert, "whole_system", "lambda_min_S", default=math.nan)),
        "attitude_faster": P["summary"]["time_scale_ratio"] > 1,
    }
    return {
        "S": S, "C": C, "P": P, "timings": timings, "w": words, "tables": tables(S, C, P),
        "chans": chans, "posx": chans["position_x"], "pitch": chans["pitch"],
        "psum": P["summary"], "slow": P["summary"]["position_slow_pair"],
        "sim_slow": [_slowest(sim["poles"]) for sim in chans["position_x"]["simulated"]],
        "release": _release, "sat": _sat, "get": get, "Path": Path,
    }


def _figure_md(fig_dir: str | None):
    def figure(key: str, caption: str) -> str:
        name = FIGURES[key]
        if fig_dir is None:
            return f"*{caption}* (figure `{name}.png`, written by `osampc reproduce`)"
        return f"![{caption}]({fig_dir}/{name}.png)\n\n*{caption}* ([SVG]({fig_dir}/{name}.svg))"
    return figure


def _figure_html(fig_path: Path, md: MarkdownIt):
    def figure(key: str, caption: str) -> str:
        png = fig_path / f"{FIGURES[key]}.png"
        if not png.exists():
            return f"<p><em>(figure {FIGURES[key]} not generated)</em></p>"
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        return (f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}"/>'
                f"<figcaption>{md.renderInline(caption)}</figcaption></figure>")
    return figure


FILTERS = {"poles": lambda pairs, spec=".3f": _pole_set(pairs, spec),
           "pct": lambda x, spec=".2f": _pct(x, spec)}

CSS = ("body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;"
       "padding:0 1rem;line-height:1.45;color:#222}table{border-collapse:collapse;"
       "margin:0.8rem 0}td,th{border:1px solid #bbb;padding:0.25rem 0.5rem;"
       "font-size:0.9rem}th{background:#f0f0f0}figure{margin:1rem 0}img{max-width:100%}"
       "figcaption{font-size:0.9rem;color:#444}code{background:#f4f4f4;padding:0 0.2rem}")


def markdown(ctx: dict, fig_dir: str | None) -> str:
    """The report as Markdown; figures as links into fig_dir (None: named only)."""
    return render("report.md.j2", filters=FILTERS, figure=_figure_md(fig_dir), **ctx)


def html_page(ctx: dict, fig_path: Path) -> str:
    """The report as one self-contained HTML page (figures inlined as PNG data)."""
    md = MarkdownIt("commonmark", {"html": True}).enable("table")
    text = render("report.md.j2", filters=FILTERS, figure=_figure_html(fig_path, md), **ctx)
    return render("report.html.j2", css=CSS, body=md.render(text))


def write_report(out: str | Path, timings: dict | None = None, docs: str | Path | None = None) -> dict:
    out = Path(out)
    if timings is not None:
        (out / "timings.json").write_text(json.dumps(timings, indent=2) + "\n")
    ctx = context(out, timings)
    md = out / "report.md"
    md.write_text(markdown(ctx, "figures"), encoding="utf-8")
    h = out / "report.html"
    h.write_text(html_page(ctx, out / "figures"), encoding="utf-8")
    paths = {"md": md, "html": h}
    if docs is not None:
        docs = Path(docs)
        text = ("<!-- Generated by `osampc reproduce --docs " + str(docs) + "` from the template "
                "src/osampc/templates/report.md.j2: do not edit by hand; every number is read "
                "from the runs' summary.json, certificate/NAME.json and poles.json. The figures "
                "are written by `osampc reproduce` (or `make demo`) to "
                "results/reproduce/figures/. -->\n\n" + markdown(ctx, None))
        docs.parent.mkdir(parents=True, exist_ok=True)
        docs.write_text(text, encoding="utf-8")
        paths["docs"] = docs
    return paths
