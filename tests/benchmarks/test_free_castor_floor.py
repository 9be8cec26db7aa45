"""The free-castor floor (benchmarks/free_castor_floor.py): the moment balance about the main axle that sets the
lateral probe force while the tail wheel is free, checked against the plant under a controller."""

from __future__ import annotations

import importlib.util
import json

import pytest

from heliman_env.model import load_aircraft
from tests import ROOT

_spec = importlib.util.spec_from_file_location("free_castor_floor", ROOT / "benchmarks" / "free_castor_floor.py")
FLOOR = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(FLOOR)


def test_levers_are_the_hand_moment_arms():
    """Main axle +1.50 m, probe +0.10 m, lateral centre of pressure -1.00 m, castor pivot -3.33 m (sh60b.toml)."""
    k = FLOOR.levers(load_aircraft("sh60b"))
    assert k["weight"] == pytest.approx(1.50 / 1.40)
    assert k["side_drag"] == pytest.approx(2.50 / 1.40)
    assert k["castor_weight"] == pytest.approx(0.5 * 4.83 / 1.40)


def test_pid_traverse_lateral_probe_force_follows_the_floor(tmp_path):
    """Under the PID baseline in gusty side winds, the plant's lateral probe force with the castor free is the
    floor computed from the wind and the deck alone (slope 1 within 5 %, closely correlated): the controller
    does not set it."""
    out = tmp_path / "floor.json"
    assert FLOOR.main(["--task", "traverse", "--condition", "windy", "--episodes", "2", "--line", "5",
                       "--out", str(out)]) == 0
    (row,) = json.loads(out.read_text())["rows"]
    assert row["episodes"] == 2 and row["samples"] > 100
    assert row["slope"] == pytest.approx(1.0, abs=0.05)
    assert row["correlation"] > 0.95
