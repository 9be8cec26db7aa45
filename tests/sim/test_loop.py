"""heliman_env/sim/loop.py: a run whose plant goes non-finite stops at the first non-finite step, keeps its finite
rows, and says why (meta.json, a NonFiniteError naming the scenario), with a table or a controller."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from heliman_env.cli import main
from heliman_env.model import Plant
from heliman_env.sim.scenario import load_scenario
from heliman_env.sim.simulate import run_scenario
from tests.sim.test_scenario import scenario


def rows(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def inject_nan_at(monkeypatch: pytest.MonkeyPatch, call: int) -> None:
    """Plant.step, on its call number `call`, steps with a NaN probe force: the state goes non-finite there."""
    original = Plant.step
    count = [0]

    def step(self: Plant, n_substeps: int = 1) -> None:
        count[0] += 1
        if count[0] == call:
            self.set_probe_force(math.nan, math.nan)
        original(self, n_substeps)

    monkeypatch.setattr(Plant, "step", step)


def test_a_run_that_goes_non_finite_stops_keeps_its_finite_rows_and_says_why(tmp_path: Path, capsys,
                                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """Control period 15 (t = 1.4 -> 1.5 s) goes NaN: the history keeps t = 0 ... 1.4 (15 rows), meta.json
    says where the run stopped, and the command fails with one line."""
    inject_nan_at(monkeypatch, 15)
    out = tmp_path / "run"
    assert main(["simulate", "steady-tow", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "went non-finite at t = 1.5 s" in err and "rows up to t = 1.4 s" in err and err.count("\n") == 1
    text = rows(out / "history.csv")
    assert len(text) == 1 + 15 and float(text[-1][0]) == pytest.approx(1.4)
    assert not any("nan" in v.lower() or "inf" in v.lower() for r in text[1:] for v in r)
    meta = json.loads((out / "meta.json").read_text())
    assert meta["complete"] is False and meta["rows"] == 15
    assert meta["stopped"]["reason"] == "non-finite" and meta["stopped"]["t"] == pytest.approx(1.5)
    assert meta["stopped"]["last_finite_row_t"] == pytest.approx(1.4)


def test_a_controller_run_that_goes_non_finite_stops_too(tmp_path: Path, capsys,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    inject_nan_at(monkeypatch, 8)
    out = tmp_path / "run"
    assert main(["simulate", "default", "--out", str(out), "--no-plot"]) == 2
    assert "went non-finite at t = 0.8 s" in capsys.readouterr().err
    meta = json.loads((out / "meta.json").read_text())
    assert meta["complete"] is False and meta["rows"] == 8


def test_a_valid_aircraft_the_integrator_cannot_follow_stops_with_a_named_error(tmp_path: Path, capsys) -> None:
    """Found by the fuzz suite: a kingpin radius of 1 m (20 times the SH-60B's) passes every file check, but
    its castor friction is too stiff for RK4 at 0.01 s once the castor swings: the run stops at the first
    non-finite step, with finite rows only and a non-zero exit."""
    import re

    text = (Path(__file__).resolve().parents[2] / "heliman_env/data/aircraft/sh60b.toml").read_text()
    (tmp_path / "wide.toml").write_text(re.sub(r"kingpin_radius = [0-9.]+", "kingpin_radius = 1.0", text))
    path = scenario(tmp_path, """
        aircraft = "wide.toml"
        duration = 5.0
        [initial]
        heading_deg = 10.0
        castor_deg = 30.0
        [control]
        rsd_velocity = [0.2, 0.05]
    """)
    out = tmp_path / "run"
    assert main(["simulate", str(path), "--out", str(out), "--no-plot"]) == 2
    assert "went non-finite" in capsys.readouterr().err
    text_rows = rows(out / "history.csv")
    assert 1 < len(text_rows) < 52 and all(math.isfinite(float(v)) for r in text_rows[1:] for v in r)
    meta = json.loads((out / "meta.json").read_text())
    assert meta["complete"] is False and meta["rows"] == len(text_rows) - 1


def test_a_run_non_finite_from_its_first_row_records_nothing_and_says_so(tmp_path: Path) -> None:
    from heliman_env.sim.controls import ControlCommand

    class NaNForce:
        def command(self, t: float, plant: Plant) -> ControlCommand:
            return ControlCommand("probe_force", fx=math.nan, fy=0.0)

    s = load_scenario("steady-tow")
    _, rec = run_scenario(s, NaNForce(), duration=1.0, progress=True, history=tmp_path / "history.csv")
    assert rec.count == 0 and rec.nonfinite is not None and rec.nonfinite["last_finite_row_t"] is None
    assert rows(tmp_path / "history.csv") == [rec.columns]
