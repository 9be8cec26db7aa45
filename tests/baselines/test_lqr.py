"""baselines/lqr.py: the linearisation (python-control's Jacobian against the plant's own), the design's
open- and closed-loop poles, and the gain-scheduled controller on seeded scenarios."""

from __future__ import annotations

import numpy as np
import pytest

import heliman_env  # noqa: F401
from baselines.lqr import LQRSettings, design, linearise
from heliman_env.bench import run_bench


@pytest.fixture(scope="module")
def linear_model():
    return linearise(0.2)


def test_lqr_linear_model_is_the_jacobian_of_the_plant_derivative(linear_model):
    """python-control's linearisation of the nlsys is the Jacobian of the plant's own lateral derivative
    (which tests/model/test_linear.py checks against the batched plant's RK4 step)."""
    lin, op = linear_model
    n = len(op.lateral_derivative(np.zeros(7 + op.n_tires), 0.0))
    eps = 1e-6
    jac = np.column_stack([(op.lateral_derivative(eps * e, 0.0) - op.lateral_derivative(-eps * e, 0.0)) / (2 * eps)
                           for e in np.eye(n)])
    # python-control differences forward, this test centrally: agreement to 1e-3 of the largest entry
    np.testing.assert_allclose(np.asarray(lin.A), jac, rtol=1e-3, atol=1e-3 * np.abs(jac).max())


def test_lqr_open_loop_instability_and_closed_loop_stability(linear_model):
    lin, _op = linear_model
    poles = np.linalg.eigvals(np.asarray(lin.A))
    unstable = poles[poles.real > 1e-6]
    a = 1.5 - 0.1  # main axle ahead of the probe, m
    assert len(unstable) == 1 and unstable[0].real == pytest.approx(0.2 / a, rel=0.15)  # V / a, forward tow
    aft = np.linalg.eigvals(np.asarray(linearise(-0.2)[0].A))
    assert np.all(aft.real < 1e-6)  # towing aft is stable
    for v in (0.05, 0.25, -0.1):
        d = design(v, LQRSettings())
        n = d.A.shape[0]
        Aa = np.block([[d.Ad, d.Bd], [np.zeros((1, n)), np.ones((1, 1))]])
        Ba = np.vstack([d.Bd, np.ones((1, 1))])
        assert np.abs(np.linalg.eigvals(Aa - Ba @ d.K)).max() < 1.0


def test_lqr_controller_traverses_seeded_scenarios():
    r = run_bench("lqr", "traverse", "calm", episodes=2, record_traces=False)
    assert all(e["success"] for e in r.episodes)
    assert r.summary["peak_probe_force_kN"] < 25.0
    with pytest.raises(ValueError, match="LQR weights: unknown key 'q_zz'"):
        run_bench("lqr", "traverse", "calm", episodes=1, options={"weights": {"q_zz": 1.0}})
