"""The time-step convergence of the whole HeliMan plant (docs/model.md, "Time-step convergence study"):
halving the default step changes the trajectory of benchmarks/convergence.py by under half a percent.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from tests import ROOT

BENCHMARK = ROOT / "benchmarks" / "convergence.py"


# ======================================================================================= 7. convergence
def load_benchmark():
    spec = importlib.util.spec_from_file_location("heliman_convergence_benchmark", BENCHMARK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_halving_the_default_step_changes_the_trajectory_by_under_half_a_percent(aircraft, deck):
    """The 60 s convergence trajectory of benchmarks/convergence.py (yawed start, lateral straightening,
    fore-aft traverse and backing with float toggles, castor free): the criterion for dt of docs/model.md,
    "Time-step convergence study"."""
    bench = load_benchmark()
    coarse = bench.run_trajectory(0.01, aircraft, deck)
    fine = bench.run_trajectory(0.005, aircraft, deck)
    # the trajectory is a real test: it yaws, swings the castor round and loads the probe
    assert np.ptp(fine["psi"]) > math.radians(20.0)
    assert np.ptp(fine["gamma"]) > math.radians(150.0)
    assert np.ptp(fine["probe_fx"]) > 5000.0 and np.ptp(fine["probe_fy"]) > 5000.0
    errors = bench.relative_errors(coarse, fine)
    assert set(errors) == {"x", "y", "psi", "gamma", "probe_fx", "probe_fy"}
    for name, err in errors.items():
        assert err < 0.005, f"{name}: {100 * err:.3g} % change when halving dt = 0.01 s"
