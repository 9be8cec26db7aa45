"""Classical baselines: PID, LQR (linearisation, design, schedule) and operator controllers on seeded
scenarios, their configuration errors, the castor toggle logic and the PID tuning script's pieces."""

from __future__ import annotations

import numpy as np
import pytest

import heliman_env  # noqa: F401
from baselines.common import CastorLogic, FloatLogic, force_limit_scale, stopping_speed
from baselines.lqr import LQRSettings, design, linearise
from baselines.pid import PIDController, load_pid_gains
from baselines.tune_pid import objective, write_config
from heliman_env.bench import run_bench


# ---------------------------------------------------------------------------------------------- PID
@pytest.mark.parametrize("task", ["traverse", "straighten"])
def test_pid_succeeds_on_seeded_calm_scenarios_within_the_force_limit(task):
    r = run_bench("pid", task, "calm", episodes=4, record_traces=False)
    assert [e["success"] for e in r.episodes] == [True] * 4, r.episodes
    assert r.summary["peak_probe_force_kN"] < 25.0
    assert r.summary["force_limit_episodes"] == 0
    assert r.summary["travel_limit_hits"] == 0


def test_pid_traverse_stows_within_tolerance_and_stops():
    r = run_bench("pid", "traverse", "calm", episodes=2, record_traces=True)
    for e in r.episodes:
        assert abs(e["final_x_m"] - 18.0) < 0.15 and abs(e["final_y_m"]) < 0.15 and abs(e["final_heading_deg"]) < 1
        assert e["time_to_complete_s"] < 100.0
    trace = r.traces[0]
    assert np.max(trace["cmd_vx"]) == pytest.approx(1.0)  # tows at the RSD's full fore-aft speed
    assert np.max(trace["locked"]) == 0.0  # the tail wheel stays free: PID steers the forward tow


def test_pid_config_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match="unknown key 'kp_z'"):
        PIDController(gains={"kp_z": 1.0})
    with pytest.raises(FileNotFoundError, match="not found"):
        PIDController(config=tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[traverse]\nkp_yy = 0.3\n")
    with pytest.raises(ValueError, match=r"bad\.toml: unknown key traverse\.kp_yy; allowed: acceleration"):
        load_pid_gains(bad, "traverse")
    with pytest.raises(ValueError, match="unknown option 'gain'"):
        run_bench("pid", "traverse", "calm", episodes=1, options={"gain": 1})


def test_steer_switch_holds_the_desired_mode_and_float_has_hysteresis():
    c = CastorLogic(3)
    assert list(c(np.array([1, 0, 1]), True)) == [1.0, -1.0, 1.0]  # the switch position of the desired mode
    assert list(c(np.array([1, 0, 1]), True)) == [1.0, -1.0, 1.0]  # held, step after step
    assert list(c(np.array([1, 1, 0]), False)) == [-1.0, -1.0, -1.0]  # no steer action: the castor stays free
    f = FloatLogic(1)
    assert [bool(f(np.array([v]), 10.0, 2.0)[0]) for v in (5, 11, 5, 3, 1, 5)] == [False, True, True, True, False,
                                                                                  False]
    assert list(force_limit_scale(np.array([0.0, 15e3, 18.5e3, 22e3, 30e3]), 15e3, 22e3)) == [1, 1, 0.5, 0, 0]
    v = stopping_speed(np.array([10.0, 0.1, -0.1, 0.0]), 0.25, 0.05, 0.5)
    assert v == pytest.approx([0.25, 0.05, -0.05, 0.0])


# ---------------------------------------------------------------------------------------------- LQR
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


# ---------------------------------------------------------------------------------------------- operator
def test_operator_flies_the_joystick_bang_bang():
    r = run_bench("operator", "traverse", "calm", episodes=2)
    assert r.summary["action_mode"] == "joystick"
    assert all(e["success"] for e in r.episodes)
    lateral = np.concatenate([r.traces[i]["cmd_vy"] for i in (0, 1)])
    assert set(np.unique(lateral)) <= {-1.0, 0.0, 1.0} and np.any(lateral != 0)


# ---------------------------------------------------------------------------------------------- tuning
def test_tuning_objective_and_config_writer(tmp_path):
    class R:
        def __init__(self, eps):
            self.episodes = eps
            self.summary = {"rsd_force_limit_kN": 25.0}

    e = {"success": True, "time_to_complete_s": 60.0, "peak_probe_force_kN": 20.0, "force_limit_steps": 0,
         "peak_side_force_ratio": 0.5, "cost": 10.0}
    fail = {**e, "success": False, "force_limit_steps": 3}
    j, info = objective([R([e, fail])], episode_time=120.0)
    expected = 100 * 0.5 + 10 * 90 / 120 + 20 * 0.2 + 5 * 0.5 + 2 * 0.5 + 1.0
    assert j == pytest.approx(expected) and info["success_rate"] == 0.5
    path = tmp_path / "pid.toml"
    path.write_text("[default]\nfloat_on = 11000.0\n\n[straighten]\nkp_y = 0.2\n")
    gains = {**vars(load_pid_gains(path, "traverse")), "kp_psi": 0.9}
    write_config(path, "traverse", gains, "a note")
    assert load_pid_gains(path, "traverse").kp_psi == 0.9
    assert load_pid_gains(path, "traverse").float_on == 11000.0
    assert load_pid_gains(path, "straighten").kp_y == 0.2  # other tables kept
    assert "# a note" in path.read_text()


@pytest.mark.parametrize(("controller", "text", "message"), [
    ("pid", "[travers]\nkp_y = 0.1\n", "unknown section [travers]; allowed: [default], [straighten]"),
    ("pid", "[stow]\nkp_yy = 0.1\n", "unknown key stow.kp_yy"),
    ("pid", "kp_y = 0.1\n", "unknown key kp_y; allowed: [default]"),
    ("lqr", "[lqr]\nq_yy = 1.0\n", "unknown key lqr.q_yy; allowed: castor_clip"),
    ("lqr", "[supervisor.travers]\nkp_y = 1.0\n", "unknown section [supervisor.travers]"),
    ("lqr", "[lqrr]\nq_psi = 1.0\n", "unknown section [lqrr]; allowed: [lqr], [supervisor]"),
    ("operator", "[default]\nspeed_fractio = 0.5\n", "unknown key default.speed_fractio"),
    ("mpc", "[mpc.travers]\nmoves = 3\n", "unknown section [mpc.travers]"),
    ("operator", "[traverse]\nreaction_steps = 1000000000\n", "reaction_steps=1000000000 must be an integer from 0 to"),
    ("operator", "[traverse]\nwait_steps = 2.5\n", "wait_steps=2.5 must be an integer"),
    ("mpc", "[mpc]\nmoves = 1000000\n", "moves=1000000 must be an integer from 0 to 1000"),
    ("lqr", "[lqr]\nspeeds = [" + ", ".join(["0.1"] * 40) + "]\n", "must be a list of at most 32 entries"),
])  # fmt: skip
def test_a_controller_config_with_an_unknown_key_or_section_is_one_line(tmp_path, capsys, controller, text,
                                                                         message):
    """A misspelt section or key would be ignored silently (the defaults used, exit 0): it is an error naming
    the file, for the whole file, whatever task runs; a count or list that sizes the controller's arrays or
    designs is bounded."""
    from heliman_env.cli import main

    config = tmp_path / "c.toml"
    config.write_text(text)
    assert main(["bench", "--task", "traverse", "--controller", controller, "--config", str(config), "--episodes",
                 "1", "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heliman bench: error: ") and err.count("\n") == 1 and message in err, err
    assert str(config) in err or "config [" in err or "MPC config" in err or "LQR config" in err, err
    assert not (tmp_path / "out").exists()
