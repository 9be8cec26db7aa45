"""heliman_env/bench/runner.py: what a bench run would hold in memory is bounded before it runs (the traces
a controller's own control period sets)."""

from __future__ import annotations

import time

import pytest

from heliman_env.bench import run_bench
from heliman_env.model import ParameterError


def test_traces_beyond_their_bound_are_refused_before_the_run() -> None:
    """A controller (a policy's env record) at a control period of 1 ms: 250,000 steps of 100 envs' traces, 2.8
    GiB; refused at once, with the two ways out."""
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"would take 2\.8 GiB, at most 1: use a smaller --batch-size"):
        run_bench("zero", "stow", "calm", env_kwargs={"control_period": 0.001, "physics_dt": 0.001})
    assert time.perf_counter() - t0 < 30
