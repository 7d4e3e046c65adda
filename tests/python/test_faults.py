"""A run's fault has one format (osampc/faults.py): what compare's status, a campaign row's
fault, the report's counts and the plot's legend show are derived from it, so a stored
text gives back the label of the fault that wrote it."""
import math

import numpy as np
import pytest

from osampc import _native as nat
from osampc.campaign import chunks
from osampc.compare.render import _failure
from osampc.compare.run import FAILED, _failed
from osampc.faults import DIVERGED_M, error_fault, flight_fault, label_of

FLOWN = dict(non_finite=False, rolled_over_at=None, max_pos_err=0.3)


def every_fault():
    return [flight_fault(**{**FLOWN, "stopped": {"time_s": 1.25, "kind": "speed"}}),
            flight_fault(**{**FLOWN, "non_finite": True}),
            flight_fault(**{**FLOWN, "rolled_over_at": 8.27}),
            flight_fault(**{**FLOWN, "max_pos_err": 30.5}),
            error_fault(ValueError("bad: thing\nsecond line"))]


@pytest.mark.parametrize("fault", every_fault(), ids=lambda f: f.kind)
def test_a_stored_text_gives_back_its_label(fault):
    assert label_of(fault.text) == fault.label
    assert _failure(FAILED + fault.text) == fault.label   # compare's legend, from its status


def test_the_labels_and_texts():
    texts = [f.text for f in every_fault()]
    assert texts == ["stopped at t = 1.250 s: speed", "non-finite state",
                     "rolled over at t = 8.270 s", "diverged (position error 30.5 m)",
                     "ValueError: bad: thing"]
    assert [f.label for f in every_fault()] == ["stopped: speed", "non-finite state",
                                                "rolled over", "diverged", "error: ValueError"]
    assert label_of("") == ""
    # a campaign written before faults.py prefixed an exception's line with "error: "
    assert label_of("error: ValueError: bad: thing") == "error: ValueError"


def test_one_fault_a_run_in_the_order_of_the_checks():
    stop = {"time_s": 2.0, "kind": "altitude"}
    worst = dict(non_finite=True, rolled_over_at=3.0, max_pos_err=1e3)
    assert flight_fault(**worst, stopped=stop).kind == "stopped"
    assert flight_fault(**worst).kind == "non-finite state"
    assert flight_fault(**{**worst, "non_finite": False}).kind == "rolled over"
    assert flight_fault(**{**worst, "non_finite": False, "rolled_over_at": math.nan}).kind == \
        "diverged"
    assert flight_fault(**{**FLOWN, "max_pos_err": DIVERGED_M}) is None  # "above" the limit
    assert flight_fault(**{**FLOWN, "max_pos_err": np.nextafter(DIVERGED_M, 1e9)}).kind == \
        "diverged"


def test_compare_and_campaign_write_the_same_text():
    """compare's status and a campaign row's fault from the same numbers."""
    values = np.zeros(len(nat.RUN_METRICS))
    values[nat.RUN_METRICS.index("rolled_over_at")] = math.nan
    values[nat.RUN_METRICS.index("max_pos_err")] = 25.25
    fault = flight_fault(**{**FLOWN, "max_pos_err": 25.25})
    assert chunks._fault(values) == fault.text
    assert _failed(RuntimeError("boom")) == FAILED + "RuntimeError: boom"
