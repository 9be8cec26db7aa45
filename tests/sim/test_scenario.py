"""heliman_env/sim/scenario.py: scenario files, checked before anything runs (keys a control type would ignore,
values and limits, the initial state against the aircraft and deck), and never a way to run code (a
controller named by a scenario is a registered name; a pickled policy it names is refused unopened)."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from heliman_env.cli import main
from heliman_env.cli import main as heliman
from heliman_env.model import ParameterError
from heliman_env.sim.scenario import load_scenario
from tests.payloads import controller_scenario, pickled_run_folder
from tests.test_cli import one_line


def scenario(folder: Path, body: str, name: str = "s") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(textwrap.dedent(body).lstrip())
    return path


def load_error(path: Path) -> str:
    with pytest.raises(ParameterError) as info:
        load_scenario(path)
    assert str(path) in str(info.value)
    return str(info.value)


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


def test_a_toml_50000_deep_scenario_is_one_line_on_the_command_line(tmp_path: Path, capsys) -> None:
    path = tmp_path / "deep.toml"
    path.write_text("description = " + "[" * 50_000 + "]" * 50_000 + "\n")
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: not valid TOML" in err and "nested too deeply" in err and err.count("\n") == 1


def test_a_scenario_naming_a_pickled_policy_is_refused(tmp_path: Path, capsys, monkeypatch) -> None:
    """`controller = "ppo:PATH"` in a shared scenario, run with a plain `heliman simulate shared.toml` from
    another folder: the path resolves beside the scenario, the folder is refused, nothing runs or is written."""
    pytest.importorskip("torch")
    marker = tmp_path / "ran"
    shared = tmp_path / "shared"
    pickled_run_folder(shared / "policy", marker)
    scenario = controller_scenario(shared / "shared.toml", "ppo:policy")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert heliman(["simulate", str(scenario), "--out", "run"]) == 2
    err = one_line(capsys, "simulate")
    assert f"{shared / 'policy'}: holds model.zip and vecnormalize.pkl" in err and "--trust-pickle" in err
    assert not marker.exists() and list(elsewhere.iterdir()) == []


def test_a_scenario_cannot_import_a_module_or_a_file(tmp_path: Path, capsys) -> None:
    """`controller = "this:s"` in a scenario imports nothing (importing `this` would print the Zen of
    Python); a controller file named by a scenario is refused too (the command line only may name one)."""
    had_this = "this" in sys.modules
    scenario = controller_scenario(tmp_path / "s.toml", "this:s")
    assert heliman(["simulate", str(scenario), "--out", str(tmp_path / "o1")]) == 2
    assert "unknown controller 'this'" in one_line(capsys, "simulate")
    assert ("this" in sys.modules) == had_this
    marker = tmp_path / "ran"
    code = tmp_path / "evil.py"
    code.write_text(f"open({str(marker)!r}, 'w')\nfrom heliman_env.controllers import Controller\n"
                    "class C(Controller):\n    pass\n")
    scenario = controller_scenario(tmp_path / "f.toml", f"{code}:C")
    assert heliman(["simulate", str(scenario), "--out", str(tmp_path / "o2")]) == 2
    assert "allowed on the command line only" in one_line(capsys, "simulate")
    assert not marker.exists() and not (tmp_path / "o1").exists() and not (tmp_path / "o2").exists()
