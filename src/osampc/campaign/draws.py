"""Run i's drawn parameters and noise seed, from (campaign seed, i) alone.

numpy SeedSequence(seed, spawn_key=(i, ...)) gives independent streams per
run: spawn_key (i, 0) the run's noise seed (one uint64: the simulator's
osa_sim_seed_vehicle seeds the vehicle's measurement and turbulence streams
from it), (i, 1, k) parameter k's stream. Nothing depends on which chunk,
worker, process or machine computes a run, so the dataset is the same bit for
bit however the runs are scheduled; adding a parameter at the end of the file
leaves the earlier parameters' draws unchanged.

Truncated normal: the inverse CDF of one uniform (scipy.stats.truncnorm.ppf),
one draw per run whatever the bounds (no rejection loop)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scenario import Scenario, ScenarioError, parse_scenario
from .parameters import PathError, scenario_with
from .spec import Campaign, CampaignError, Choice, Fixed, Normal, TruncatedNormal, Uniform


@dataclass(frozen=True)
class Draw:
    run: int
    seed: int                  # the run's noise seed (uint64)
    params: dict[str, float]   # dotted path -> drawn value, in the file's order


def noise_seed(campaign_seed: int, run: int) -> int:
    ss = np.random.SeedSequence(campaign_seed, spawn_key=(run, 0))
    return int(ss.generate_state(1, dtype=np.uint64)[0])


def _value(p, rng: np.random.Generator) -> float:
    if isinstance(p, Fixed):
        return float(p.value)
    if isinstance(p, Uniform):
        return float(rng.uniform(p.low, p.high))
    if isinstance(p, Normal):
        return float(rng.normal(p.mean, p.std))
    if isinstance(p, TruncatedNormal):
        # imported here: scipy.stats costs 0.55 s per process, and every campaign worker
        # imports this module (bench/bench_campaign.py, the machinery's overhead)
        from scipy.stats import truncnorm  # noqa: PLC0415
        a, b = (p.low - p.mean) / p.std, (p.high - p.mean) / p.std
        return float(truncnorm.ppf(rng.random(), a, b, loc=p.mean, scale=p.std))
    if isinstance(p, Choice):
        return float(p.values[int(rng.integers(len(p.values)))])
    raise TypeError(p)  # pragma: no cover - the schema admits only the above


def draw(campaign: Campaign, run: int) -> Draw:
    seed = campaign.spec.seed
    params = {}
    for k, p in enumerate(campaign.spec.parameter):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, 1, k)))
        params[p.path] = _value(p, rng)
    return Draw(run, noise_seed(seed, run), params)


def scenario_of(campaign: Campaign, d: Draw) -> Scenario:
    """The validated scenario of a draw; CampaignError naming the run and the field."""
    try:
        data = scenario_with(campaign.base, d.params)
    except PathError as exc:
        raise CampaignError(campaign.source, [f"parameter {exc}"]) from None
    try:
        return parse_scenario(data, f"run {d.run}")
    except ScenarioError as exc:
        drawn = ", ".join(f"{k} = {v:.6g}" for k, v in d.params.items())
        raise CampaignError(campaign.source, [f"run {d.run} (drawn {drawn}) gives an invalid "
                                              f"scenario: {exc.problems[0]}"]
                            + [f"  {p}" for p in exc.problems[1:]]) from None
