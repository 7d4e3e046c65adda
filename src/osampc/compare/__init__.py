"""`osampc compare`: every controller of the registry on every scenario, one table (issue 5).

  osampc compare --scenarios scenarios/bench/*.toml --controllers all [--out DIR] [--jobs N]
  python -m osampc.compare --write-doc [--results DIR] [--doc docs/benchmarks.md]

Every run is a run of the C simulator with its controller interface (simulate.simulate(sc,
controller=...), docs/controller-interface.md); the controllers and the loop each runs in are
those of osampc.controllers.

  run.py      running: one (scenario, controller) run, the batch of them
  metrics.py  the numbers: each run's metrics, the comparisons the doc states
  render.py   presentation: table.csv / table.md, plots, docs/benchmarks.md (Jinja2 template)
  command.py  the command line and the files of a batch
"""

from ..controllers import osa_scenario
from .command import add_commands, compare, main
from .metrics import compute_metrics, reference
from .run import Run, run_one, run_scenario

__all__ = ["Run", "add_commands", "compare", "compute_metrics", "main", "osa_scenario",
           "reference", "run_one", "run_scenario"]
