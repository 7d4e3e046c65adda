"""Robustness campaigns (issue 9): Monte Carlo over a base scenario's parameters,
every controller flying the same draws, per-run metrics accumulated in C
(sim/include/osampc/run_metrics.h), streamed to a Parquet dataset.

  spec.py        the campaign file (load_campaign)
  parameters.py  dotted paths, scenario_with(base, params)
  draws.py       run i's parameters and noise seed from (campaign seed, i)
  controllers.py controller_for(name, scenario)
  chunks.py      grouping runs into C calls, one chunk's rows
  runner.py      schedulers, atomic Parquet files, campaign.json, resume
  cli.py         `osampc campaign`
  catalogue.py   the shipped campaigns as a table (README.md)
"""
