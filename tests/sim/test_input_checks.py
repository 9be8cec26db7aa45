"""The simulator's side of issue 12: scenario keys that would be ignored are errors, limits are checked with
the other arguments before anything runs, history.csv is streamed, a run that goes non-finite stops with a
named error and keeps what was finite, and meta.json tells the truth (the effective duration, the command
line). Each failing case of the campaign is here as a regression test."""

from __future__ import annotations

import csv
import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from heliman_env.cli import main
from heliman_env.errors import HeliManInputError
from heliman_env.model import ParameterError, Plant
from heliman_env.sim.controls import ControlTable, ControlTableError
from heliman_env.sim.recorder import PLOT_ROWS
from heliman_env.sim.scenario import MAX_DURATION, load_scenario
from heliman_env.sim.simulate import run_scenario


def scenario(folder: Path, body: str, name: str = "s") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(textwrap.dedent(body).lstrip())
    return path


def load_error(path: Path) -> str:
    with pytest.raises(ParameterError) as info:
        load_scenario(path)
    assert str(path) in str(info.value)
    return str(info.value)


def rows(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


# ------------------------------------------------------------------------------------ ignored keys
@pytest.mark.parametrize(("body", "expected"), [
    ('[control]\ntype = "constant"\ntable = "t.csv"\n', "control.table is not used with control.type = 'constant'"),
    ('[control]\ntype = "constant"\ntask = "stow"\n', "control.task is not used"),
    ('[control]\ntype = "table"\ntable = "t.csv"\nrsd_velocity = [0.1, 0.0]\n', "control.rsd_velocity is not used"),
    ('[control]\ntype = "table"\ntable = "t.csv"\ncontroller = "pid"\n', "control.controller is not used"),
    ('[control]\ntype = "controller"\ncontroller = "pid"\nfloat = true\n', "control.float is not used"),
    ('[initial]\ntire_deflections = [0.01, 0, 0, 0]\n[control]\ntype = "controller"\ncontroller = "pid"\n',
     "initial.tire_deflections cannot be honoured with control.type = 'controller'"),
    ('[initial]\nclaw_offset = [0.01, 0]\n[control]\ntype = "controller"\ncontroller = "pid"\n',
     "initial.claw_offset cannot be honoured"),
    ('[initial]\ntail_probe = true\n[control]\ntype = "controller"\ncontroller = "pid"\n',
     "initial.tail_probe cannot be honoured"),
])
def test_a_key_the_control_type_would_ignore_is_an_error(tmp_path: Path, body: str, expected: str) -> None:
    assert expected in load_error(scenario(tmp_path, body))


def test_a_controller_on_the_command_line_refuses_what_it_would_ignore(tmp_path: Path, capsys) -> None:
    path = scenario(tmp_path, "[initial]\ntail_probe = true\n")
    assert main(["simulate", str(path), "--controller", "zero", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "initial.tail_probe cannot be honoured by --controller zero" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------------------------ values and limits
@pytest.mark.parametrize(("body", "expected"), [
    ("seed = 1.5\n", "seed = 1.5 is invalid: expected an integer >= 0"),
    ("seed = 1.0\n", "seed = 1.0 is invalid"),
    ("seed = true\n", "seed = True is invalid"),
    ("[wind]\nvelocity = [1e6, 1e6]\n", "wind.velocity = [1000000.0, 1000000.0] is invalid"),
    ("duration = 1e7\n", "duration = 10000000.0 is invalid: must lie between one control period"),
    ("duration = 0.05\n", "duration = 0.05 is invalid"),
    ("dt = 1e-9\n", "dt = 1e-09 is invalid"),
    ("[initial]\nheading_deg = 1e9\n", "initial.heading_deg = 1000000000.0"),
    ('[initial]\ncastor_mode = "lock 1"\n', "initial.castor_mode = 'lock 1' is invalid"),
    ('[initial]\ncastor_mode = "lock1_0"\n', "initial.castor_mode = 'lock1_0' is invalid"),
])
def test_scenario_values_outside_their_limits_are_errors(tmp_path: Path, body: str, expected: str) -> None:
    assert expected in load_error(scenario(tmp_path, body))


@pytest.mark.parametrize(("initial", "expected"), [
    ("x = 100.0", "initial.x, initial.y = (100.0, 0.0) m is invalid: the c.m. must lie in the free region"),
    ("claw_offset = [30.0, 0.0]", "the RSD claw starts with initial.claw_offset at"),
    ("tire_deflections = [0.5, 0.0, 0.0, 0.0]", "0.5 m for tire 'main_left' is invalid: at most the tire's width"),
])
def test_the_initial_state_is_checked_against_the_aircraft_and_deck(tmp_path: Path, capsys, initial: str,
                                                                    expected: str) -> None:
    path = scenario(tmp_path, f"[initial]\n{initial}\n")
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "--no-plot"]) == 2
    assert expected in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("duration", ["inf", "nan", "1e7", "-1", "0.01"])
def test_a_bad_duration_on_the_command_line_stops_before_anything_runs(tmp_path: Path, capsys,
                                                                       monkeypatch: pytest.MonkeyPatch,
                                                                       duration: str) -> None:
    import heliman_env.sim.simulate as sim

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(sim, "run_scenario", never)
    assert main(["simulate", "steady-tow", "--duration", duration, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"--duration = {float(duration)!r} is invalid" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
    assert MAX_DURATION == 24 * 3600.0


def test_a_probe_force_table_beyond_ten_times_the_rsd_limit_is_refused(tmp_path: Path, capsys) -> None:
    (tmp_path / "f.csv").write_text("t,probe_fx,probe_fy\n0,0,0\n1,1e15,0\n")
    path = scenario(tmp_path, '[control]\ntype = "table"\ntable = "f.csv"\n')
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "column 'probe_fx': 1000000000000000.0 N at t = 1.0 s is beyond 250000 N" in err
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------------------------ files
def test_a_csv_field_over_the_field_limit_is_named(tmp_path: Path) -> None:
    path = tmp_path / "big.csv"
    path.write_text("t,rsd_vx,rsd_vy\n0,0,0\n1," + "1" * 200_000 + ",0\n")
    with pytest.raises(ControlTableError, match=r"big\.csv: row 3: not a CSV row: field larger than field limit"):
        ControlTable(path)
    path.write_text("t,rsd_vx,rsd_vy\n0,0,0\n1," + "1" * 100 + ",0\n")  # long but within the csv limit
    with pytest.raises(ControlTableError, match=r"row 3, column 'rsd_vx': '1111.*at most 64 characters"):
        ControlTable(path)


def test_non_utf8_files_are_named(tmp_path: Path) -> None:
    table = tmp_path / "latin1.csv"
    table.write_bytes("# d\xe9but\nt,rsd_vx,rsd_vy\n0,0,0\n".encode("latin-1"))
    with pytest.raises(ControlTableError, match=r"latin1\.csv: not UTF-8 text \(byte 3\)"):
        ControlTable(table)
    path = tmp_path / "s.toml"
    path.write_bytes('description = "caf\xe9"\n'.encode("latin-1"))
    assert "not UTF-8 text (byte 18" in load_error(path)


def test_a_byte_order_mark_is_allowed_and_a_nul_byte_named(tmp_path: Path) -> None:
    table = tmp_path / "bom.csv"
    table.write_bytes(b"\xef\xbb\xbft,rsd_vx,rsd_vy\n0,0.1,0\n")
    assert ControlTable(table).form == "rsd"  # as Excel writes it
    table.write_bytes(b"t,rsd_vx,rsd_vy\n0,0\x00,0\n")
    with pytest.raises(ControlTableError, match=r"row 2, column 'rsd_vx': '0\\x00' is not a number"):
        ControlTable(table)


def test_a_toml_50000_deep_scenario_is_one_line_on_the_command_line(tmp_path: Path, capsys) -> None:
    path = tmp_path / "deep.toml"
    path.write_text("description = " + "[" * 50_000 + "]" * 50_000 + "\n")
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: not valid TOML" in err and "nested too deeply" in err and err.count("\n") == 1


# ------------------------------------------------------------------------------------ meta.json
def test_meta_records_the_effective_duration_and_the_command_line(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["simulate", "steady-tow", "--duration", "2.5", "--out", str(out), "--no-plot"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["duration"] == 2.5 and meta["duration_from"] == "--duration"
    assert meta["scenario"]["duration"] == load_scenario("steady-tow").duration  # the file's own, kept apart
    assert meta["complete"] is True and meta["rows"] == 26 and meta["simulated_time_s"] == pytest.approx(2.5)
    cli = meta["command_line"]
    assert cli["duration"] == 2.5 and cli["no_plot"] is True and cli["out"] == str(out) and cli["controls"] is None


# ------------------------------------------------------------------------------------ streaming
def test_history_is_streamed_to_the_file_not_kept_in_memory(tmp_path: Path) -> None:
    path = tmp_path / "history.csv"
    seen: list[int] = []

    class Peek:  # a hook that counts the file's lines during the run
        def start(self, stepper: object) -> None: ...

        def after_step(self, stepper: object, k: int) -> None:
            if k == 49:
                seen.append(len(path.read_text().splitlines()))

        def end(self, stepper: object) -> None: ...

    _, rec = run_scenario(load_scenario("steady-tow"), duration=30.0, progress=False, history=path,
                          extra_hooks=(Peek(),))
    assert rec.rows == [] and rec.count == 301
    assert seen and seen[0] >= 20, "rows reach the file while the run goes on (51 recorded by then)"
    text = rows(path)
    assert len(text) == 302 and text[0] == rec.columns
    h = rec.to_arrays()
    assert len(h["t"]) == 301 and h["t"][-1] == float(text[-1][0])


def test_plots_read_back_a_bounded_number_of_rows_first_and_last_included(tmp_path: Path) -> None:
    path = tmp_path / "history.csv"
    s = load_scenario("steady-tow")
    _, rec = run_scenario(s, duration=2100.0, progress=False, history=path)
    assert rec.count == 21001 > PLOT_ROWS == 20_000  # the documented bound (docs/simulator.md)
    h = rec.to_arrays()
    text = rows(path)
    assert len(h["t"]) == 20_000
    assert h["t"][0] == float(text[1][0]) and h["x"][-1] == float(text[-1][1])
    assert np.all(np.diff(h["t"]) > 0)


# ------------------------------------------------------------------------------------ non-finite runs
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


def test_input_errors_of_the_simulator_are_the_projects_input_errors() -> None:
    assert issubclass(ControlTableError, HeliManInputError)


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


def test_controls_on_the_command_line_replace_a_controller_scenario(tmp_path: Path) -> None:
    """Found by the campaign: `--controls` on the default (controller) scenario was silently ignored."""
    table = tmp_path / "t.csv"
    table.write_text("t,rsd_vx,rsd_vy\n0,0.1,0\n2,0.1,0\n")
    out = tmp_path / "run"
    assert main(["simulate", "default", "--controls", str(table), "--duration", "2", "--out", str(out),
                 "--no-plot"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["control_source"] == f"table:{table}" and "outcome" not in meta
    assert main(["simulate", "default", "--controls", str(tmp_path / "none.csv"), "--out", str(tmp_path / "x")]) == 2


def test_a_run_non_finite_from_its_first_row_records_nothing_and_says_so(tmp_path: Path) -> None:
    from heliman_env.sim.controls import ControlCommand

    class NaNForce:
        def command(self, t: float, plant: Plant) -> ControlCommand:
            return ControlCommand("probe_force", fx=math.nan, fy=0.0)

    s = load_scenario("steady-tow")
    _, rec = run_scenario(s, NaNForce(), duration=1.0, progress=True, history=tmp_path / "history.csv")
    assert rec.count == 0 and rec.nonfinite is not None and rec.nonfinite["last_finite_row_t"] is None
    assert rows(tmp_path / "history.csv") == [rec.columns]
