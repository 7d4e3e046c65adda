"""docs/benchmarks.md's prose is the template filled from the table: every comparison word
follows the numbers (synthetic tables, the words flip with them)."""

import re
from pathlib import Path

from osampc import controllers
from osampc.compare.metrics import COLUMNS, compared, relation
from osampc.compare.render import render_doc

TEMPLATES = Path(__file__).resolve().parents[2] / "src" / "osampc" / "templates"
VERDICT_WORDS = ("wins", "loses", "better", "worse", "faster", "slower", "cheaper", "dearer")


def _rows(osa_z: float, lqr_z: float) -> list[dict]:
    rows = []
    for c in controllers.BENCHMARK:
        row = {k: 0.0 for k, _, _ in COLUMNS[3:]}
        row.update(scenario="drop", controller=c, status="ok", rmse_z=0.2, drop_dev=0.5,
                   recovery_s=3.0, delivered_err=-0.01, t_med_us=0.2, t_max_us=5.0,
                   rotor_viol=0.0)
        if c in ("osa", "se3"):
            row["delivered_err"] = -1.0
        rows.append(row)
    by = {r["controller"]: r for r in rows}
    by["osa-integral"]["rmse_z"] = by["osa-rotor"]["rmse_z"] = osa_z
    by["lqr"]["rmse_z"] = lqr_z
    by["nmpc"]["t_med_us"] = by["nmpc"]["t_max_us"] = 2e4
    return rows


def test_the_verdict_follows_the_numbers(tmp_path):
    win = render_doc(_rows(osa_z=0.05, lqr_z=0.10), tmp_path)
    lose = render_doc(_rows(osa_z=0.10, lqr_z=0.05), tmp_path)
    tie = render_doc(_rows(osa_z=0.100, lqr_z=0.102), tmp_path)
    assert "altitude RMSE: **OSA wins** (osa-integral 0.05 vs lqr 0.1)" in win
    assert "altitude RMSE: **OSA loses** (osa-integral 0.1 vs lqr 0.05)" in lose
    assert "altitude RMSE: a tie" in tie
    assert "the LQR with an altitude integral loses on altitude RMSE" in win
    assert "the LQR with an altitude integral wins on altitude RMSE" in lose
    assert "osa, se3 deliver in none of the 1 drop scenarios" in win
    assert "The worst ticks of nmpc" not in win  # no control period known: nothing exceeds it


def test_relation_words():
    assert compared(1.0, 2.0) == "lower" and compared(2.0, 1.0) == "higher"
    assert compared(1.0, 1.04) == "tie" and compared(0.0, 1e-9) == "tie"
    assert relation([0.5, 0.7]) == "lower" and relation([0.5, 1.0]) == "lower"
    assert relation([1.5, 2.0]) == "higher" and relation([1.0, 1.02]) == "tie"
    assert relation([0.5, 2.0]) == "mixed" and relation([]) == "none"


def test_no_verdict_word_is_written_in_the_templates():
    """Outside the Jinja tags (the word tables chosen by computed outcomes) no template
    says who wins: the text between the tags has no verdict word."""
    for path in TEMPLATES.glob("*.j2"):
        text = path.read_text(encoding="utf-8")
        prose = re.sub(r"\{\{.*?\}\}|\{%.*?%\}|\{#.*?#\}", " ", text, flags=re.S)
        for word in VERDICT_WORDS:
            assert not re.search(rf"\b{word}\b", prose, flags=re.I), (path.name, word)
