"""baselines/common.py: the shared pieces of the baselines (the steer switch, float hysteresis, force-limit
scale, stopping speed) and the controller configs checked whole against each controller's schema."""

from __future__ import annotations

import numpy as np
import pytest

import heliman_env  # noqa: F401
from baselines.common import CastorLogic, FloatLogic, force_limit_scale, stopping_speed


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
