"""The MPC baseline (baselines/mpc.py): its condensed prediction against the step-by-step recursion of the
discretised reduced model, exact zero-order hold against the matrix exponential series, the filter's
first move equal to the supervisor's command when no constraint is in the way and off it when the force
bound binds, settings errors, and a short bench run."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("control")
pytest.importorskip("quadprog")

import gymnasium as gym

import heliman_env  # noqa: F401
from baselines.mpc import O_FY, MPCController, MPCSettings, TowModel, _zoh, load_mpc_settings
from baselines.pid import ALIGN, ROLL
from heliman_env.bench import run_bench
from heliman_env.model import load_aircraft, load_deck


@pytest.fixture(scope="module")
def model():
    return TowModel(0.2, MPCSettings(), 0.1, load_aircraft(), load_deck())


def test_zero_order_hold_is_the_exponential_series():
    rng = np.random.default_rng(0)
    A, B, h = rng.normal(size=(4, 4)) * 0.3, rng.normal(size=(4, 2)), 0.5
    Phi, Gam = _zoh(A, B, h)
    series_phi = sum(np.linalg.matrix_power(A * h, k) / np.prod(range(1, k + 1)) for k in range(25))
    series_gam = sum(np.linalg.matrix_power(A * h, k) / np.prod(range(1, k + 2)) for k in range(25)) @ B * h
    np.testing.assert_allclose(Phi, series_phi, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(Gam, series_gam, rtol=1e-10, atol=1e-12)


def test_condensed_prediction_is_the_recursion_of_the_reduced_model(model):
    sys = model.red.system
    A, B = np.asarray(sys.A), np.asarray(sys.B)[:, : model.m]
    C, D = model.C0, model.D0
    rng = np.random.default_rng(1)
    z0 = rng.normal(size=model.n) * 0.01
    a = rng.normal(size=model.m * model.N) * 0.05
    z, outputs = z0.copy(), []
    for k, h in enumerate(model.h):
        Phi, Gam = _zoh(A, B, h)
        ak = a[model.m * k : model.m * (k + 1)]
        z = Phi @ z + Gam @ ak
        outputs.append(C @ z + D @ ak)
    condensed = model.Yz @ z0 + model.Ya @ a
    np.testing.assert_allclose(condensed, np.array(outputs), rtol=1e-9, atol=1e-9)
    assert model.h[0] == pytest.approx(0.1) and np.allclose(model.h[1:], 0.5) and len(model.h) == 16


def _controller_on_a_tow(settings=None):
    env = gym.make_vec("HeliMan/Traverse-v1", num_envs=1, vectorization_mode="vector_entry_point",
                       control_period=0.1)
    c = MPCController(settings=settings)
    c.setup(env)
    obs, info = env.reset(seed=1_210_000)
    c.reset(np.ones(1, dtype=bool))
    for _ in range(150):  # 15 s of the tow: under way, aligned
        obs, *_rest, info = env.step(c(obs, info))
    return env, c, obs, info


def test_filter_sends_the_supervisors_command_unless_a_constraint_binds():
    env, c, _obs, _info = _controller_on_a_tow()
    model = c.models[0.25]
    nominal = c.plant.claw_velocity[0] + np.array([0.004, -0.002])
    a = c._solve(0, model, 0.25, c.plant.probe_force_helicopter[0], np.zeros(4), 1.0, nominal)
    sent = c.plant.claw_velocity[0] + a * 0.1
    # the PID's command to 1 mm/s: q_nominal dominates, but the horizon's speed-profile cost pulls the
    # fore-aft speed slightly back toward the supervisor's 0.25 m/s
    np.testing.assert_allclose(sent, nominal, atol=1e-3)
    assert abs(sent[0] - nominal[0]) < abs(nominal[0] - 0.25)  # nearer the command than the profile
    env.close()
    env, c, _obs, _info = _controller_on_a_tow({"force_limit": 100.0})
    model = c.models[0.25]
    q, A, b = c.build_qp(0, model, 0.25, c.plant.probe_force_helicopter[0], np.zeros(4), 1.0,
                         c.plant.claw_velocity[0] + np.array([0.0, 0.01]))
    free = np.linalg.solve(model.G, -q)  # the unconstrained optimum
    assert np.any(A @ free > b + 1e-6)  # it would break a (force) row
    env.close()


def test_mpc_settings_errors():
    with pytest.raises(ValueError, match="unknown key 'horizon'"):
        load_mpc_settings(None, {"horizon": 3})
    with pytest.raises(ValueError, match="moves=1"):
        load_mpc_settings(None, {"moves": 1})
    with pytest.raises(ValueError, match="force_limit=-1"):
        load_mpc_settings(None, {"force_limit": -1})
    with pytest.raises(ValueError, match="feedforward='yes'"):
        load_mpc_settings(None, {"feedforward": "yes"})
    with pytest.raises(ValueError, match=r"phases=\['rol'\]: a list of supervisor phases from \['align', 'roll'"):
        load_mpc_settings(None, {"phases": ["rol"]})
    with pytest.raises(ValueError, match="phases='tow'"):
        load_mpc_settings(None, {"phases": "tow"})
    assert O_FY > 0


def test_mpc_traverses_and_reports_its_solve_times():
    r = run_bench("mpc", "traverse", "calm", episodes=2, record_traces=False)
    assert all(e["success"] for e in r.episodes)
    s = r.summary["controller_settings"]
    assert s["solves"] > 200 and 0 < s["solve_time_median_ms"] <= s["solve_time_max_ms"]


def test_mpc_outside_its_phases_sends_the_pids_commands():
    """With no phase of its own the MPC is the PID, episode for episode (the PID is a separate code path);
    by default it solves no QP in the straighten roll-out and does in the aft tow before it."""
    kw = {"record_traces": False, "episodes": 2}
    pid = run_bench("pid", "straighten", "sea_state", **kw).episodes
    bare = run_bench("mpc", "straighten", "sea_state", options={"settings": {"phases": []}}, **kw).episodes
    assert bare == pid
    spec_env = gym.make_vec("HeliMan/Straighten-v1", num_envs=1, vectorization_mode="vector_entry_point")
    c = MPCController()
    c.setup(spec_env)
    obs, info = spec_env.reset(seed=3)
    c.reset(np.ones(1, dtype=bool))
    solved = {ALIGN: 0, ROLL: 0}
    steps = {ALIGN: 0, ROLL: 0}
    for _ in range(200):
        before = len(c.solve_times)
        action = c(obs, info)
        phase = int(c.phase[0])
        if phase in solved:
            steps[phase] += 1
            solved[phase] += len(c.solve_times) - before
        obs, _r, terminated, truncated, info = spec_env.step(action)
        if terminated[0] or truncated[0]:
            break
    spec_env.close()
    assert steps[ALIGN] > 5 and steps[ROLL] > 5
    assert solved[ALIGN] > 0 and solved[ROLL] == 0



def test_mpc_task_tables_override_the_mpc_table(tmp_path):
    """[mpc.<task>] updates [mpc] for that task only; the `settings` option updates both; a bad value in a
    task table is refused when the controller is made, naming the table."""
    config = tmp_path / "mpc.toml"
    config.write_text("[mpc]\nshooting_offset_weight = 20.0\nmoves = 12\n\n[mpc.stow]\nshooting_offset_weight = 7.0\n")
    assert load_mpc_settings(config, task="stow").shooting_offset_weight == 7.0
    assert load_mpc_settings(config, task="stow").moves == 12
    assert load_mpc_settings(config, task="traverse").shooting_offset_weight == 20.0
    assert load_mpc_settings(config).shooting_offset_weight == 20.0
    assert load_mpc_settings(config, {"shooting_offset_weight": 3.0}, task="stow").shooting_offset_weight == 3.0
    env = gym.make_vec("HeliMan/Stow-v1", num_envs=1, vectorization_mode="vector_entry_point")
    c = MPCController(config=config)
    c.setup(env)
    env.close()
    assert c.settings.shooting_offset_weight == 7.0 and c.shooting.offset_weight == 7.0
    bad = tmp_path / "bad.toml"
    bad.write_text("[mpc]\n\n[mpc.stow]\nshooting_floor = -1\n")
    with pytest.raises(ValueError, match=r"MPC config \[mpc.stow\]: shooting_floor=-1"):
        MPCController(config=bad)
