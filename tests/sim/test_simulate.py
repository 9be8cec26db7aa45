"""The engineering simulator (`heliman simulate`, `heliman play`): control tables in their three forms,
record and replay, error messages for bad tables and scenarios, the command line's own checks (a bad
--duration, --controls over a controller scenario, --video's bound) and the run folder's outputs (meta.json
records the effective duration and the command line).

Expected values are worked out by hand from the documented parameters (RSD acceleration 0.25 m/s^2,
speeds 0.25 / 0.10 m/s, joystick deadband 0.1, Fig 14), never taken from a run of the code under test.
"""

from __future__ import annotations

import csv
import json
import math
import os
import textwrap
from pathlib import Path

import numpy as np
import pytest

from heliman_env.cli import main
from heliman_env.model import ParameterError
from heliman_env.sim.controls import ControlTable, ControlTableError
from heliman_env.sim.scenario import MAX_DURATION, build_plant, load_scenario
from heliman_env.sim.simulate import run_scenario, source_for

A_RSD = 0.25  # m/s^2, RSD claw acceleration limit (deck file)
V_X, V_Y = 0.25, 0.10  # m/s, RSD speeds
DEADBAND = 0.1  # joystick deadband (Fig 14)


def read_history(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def row_at(h: dict[str, np.ndarray], t: float) -> int:
    k = int(np.argmin(np.abs(h["t"] - t)))
    assert abs(h["t"][k] - t) < 1e-6, f"no output row at t = {t}"
    return k


def write_scenario(folder: Path, table: str | None, name: str = "s", **initial: object) -> Path:
    """A scenario next to a control table (castor locked unless given), 0.01 s steps, 0.1 s outputs."""
    init = {"castor_mode": "lock1", **initial}
    lines = [f'name = "{name}"', "duration = 6.0", "dt = 0.01", "control_period = 0.1", "output_interval = 0.1",
             "", "[initial]"]
    for key, value in init.items():
        lines.append(f"{key} = {json.dumps(value)}")
    if table is not None:
        lines += ["", "[control]", 'type = "table"', f'table = "{table}"']
    path = folder / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_table(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text).lstrip())
    return path


def simulate(scenario: Path | str, out: Path, *extra: str) -> dict[str, np.ndarray]:
    assert main(["simulate", str(scenario), "--out", str(out), "--no-plot", *extra]) == 0
    return read_history(out / "history.csv")


# ------------------------------------------------------------------------------------------------ forms
def test_rsd_velocity_table_claw_follows_the_table_after_the_acceleration_limit(tmp_path: Path) -> None:
    write_table(tmp_path, "rsd.csv", """\
        t,rsd_vx,rsd_vy,float
        0,0,0,0
        0.9,0,0,0
        1.0,0.2,0,0
        3.0,0.2,0,0
        5.0,0.0,0,0
        """)
    h = simulate(write_scenario(tmp_path, "rsd.csv"), tmp_path / "out")
    # From rest at t = 1.0 s toward 0.2 m/s at 0.25 m/s^2: v = 0.25 (t - 1) until t = 1.8 s.
    for t in (1.2, 1.5, 1.7):
        assert h["rsd_vx"][row_at(h, t)] == pytest.approx(A_RSD * (t - 1.0), abs=1e-12)
    assert h["rsd_vx"][row_at(h, 2.5)] == pytest.approx(0.2, abs=1e-12)
    # The ramp 0.2 -> 0 over 3..5 s, sampled every 0.1 s and reached within each period (steps of 0.01
    # m/s take 0.04 s at the acceleration limit): the row at t holds the command sampled at t - 0.1.
    for t in (3.6, 4.1, 4.6):
        assert h["rsd_vx"][row_at(h, t)] == pytest.approx(0.2 * (5.0 - (t - 0.1)) / 2.0, abs=1e-12)
    assert h["rsd_vx"][row_at(h, 5.5)] == pytest.approx(0.0, abs=1e-12)
    assert np.all(h["rsd_vy"] == 0.0) and np.all(h["float"] == 0.0)


def test_joystick_table_gives_the_fig14_profile(tmp_path: Path) -> None:
    write_table(tmp_path, "joy.csv", """\
        t,jx,jy,float_button,steer_button
        0,0.55,0.05,0,0
        1.9,0.55,0.05,0,0
        2.0,0.05,0,0,0
        2.9,0.05,0,0,0
        3.0,-1,0,0,0
        4.9,-1,0,0,0
        5.0,0,0.3,1,0
        6.0,0,0.3,1,0
        """)
    h = simulate(write_scenario(tmp_path, "joy.csv"), tmp_path / "out")
    # Fig 14: fore-aft ramp from the deadband, (|jx| - 0.1) / 0.9 * 0.25; lateral on/off, 0.10 m/s.
    assert h["rsd_vx"][row_at(h, 1.5)] == pytest.approx((0.55 - DEADBAND) / (1 - DEADBAND) * V_X, abs=1e-12)
    assert h["rsd_vy"][row_at(h, 1.5)] == 0.0  # jy = 0.05 is inside the deadband
    assert h["rsd_vx"][row_at(h, 2.9)] == pytest.approx(0.0, abs=1e-12)  # jx = 0.05: deadband
    assert h["rsd_vx"][row_at(h, 4.9)] == pytest.approx(-V_X, abs=1e-12)  # full stick aft
    # float_button held from t = 5.0: the lateral claw follows the float law, not the stick.
    assert h["float"][row_at(h, 5.0)] == 0.0 and h["float"][row_at(h, 5.1)] == 1.0
    table = ControlTable(tmp_path / "joy.csv")
    assert table.command(5.5).vy == pytest.approx(V_Y)  # jy = 0.3 beyond the deadband: full lateral speed


def test_probe_force_table_sets_the_probe_force(tmp_path: Path) -> None:
    write_table(tmp_path, "force.csv", """\
        t,probe_fx,probe_fy
        0,0,0
        1,2000,500
        3,2000,500
        4,0,0
        6,0,0
        """)
    h = simulate(write_scenario(tmp_path, "force.csv", castor_mode="free"), tmp_path / "out")
    # Tires, drag and joint as in the model; the force applied over the period ending at t is the table's
    # value at t - 0.1 (sampled at the period start): 2000/500 N, then the mid-ramp value at 3.5 s.
    for t, (fx, fy) in ((2.1, (2000.0, 500.0)), (3.6, (1000.0, 250.0)), (0.6, (1000.0, 250.0)),
                        (5.0, (0.0, 0.0))):
        k = row_at(h, t)
        assert (h["probe_fx"][k], h["probe_fy"][k]) == pytest.approx((fx, fy), abs=1e-9)
        c, s = math.cos(h["psi"][k]), math.sin(h["psi"][k])
        assert h["probe_fx_h"][k] == pytest.approx(c * fx + s * fy, abs=1e-9)
        assert h["probe_fy_h"][k] == pytest.approx(-s * fx + c * fy, abs=1e-9)
    # The 2 kN fore-aft pull is below the rolling resistance mu_rr m g = 2207 N, so the tires hold: the aircraft
    # rolls only its pre-rolling roll-in, quasi-statically -x_b ln(1 - 2000 / 2207) = 23.7 mm (x_b = 1 cm),
    # and springs back part of it when released; it never rolls away.
    roll_in = -0.01 * math.log(1.0 - 2000.0 / (0.025 * 9000.0 * 9.81))
    assert 0.5 * roll_in < h["x"].max() < 1.5 * roll_in, h["x"].max()
    assert 0.0 <= h["x"][-1] <= h["x"].max() and abs(h["vx"][-1]) < 1e-4


def test_linear_interpolation_and_zero_order_hold_at_mid_points(tmp_path: Path) -> None:
    path = write_table(tmp_path, "t.csv", """\
        # a comment line
        t,rsd_vx,rsd_vy,float,steer,tail_probe
        0,0,0.1,0,1,0
        2,0.2,-0.1,1,0,1
        4,0.1,0,0,0,0
        """)
    table = ControlTable(path)
    mid = table.command(1.0)
    assert (mid.vx, mid.vy) == pytest.approx((0.1, 0.0))  # continuous columns: linear
    assert (mid.float_on, mid.steer, mid.tail_probe) == (False, True, False)  # buttons: the earlier row
    mid2 = table.command(3.0)
    assert (mid2.vx, mid2.vy) == pytest.approx((0.15, -0.05))
    assert (mid2.float_on, mid2.steer, mid2.tail_probe) == (True, False, True)
    at = table.command(2.0)
    assert at.float_on and at.tail_probe and at.vx == pytest.approx(0.2)  # a row applies from its own time
    assert table.command(1.999).float_on is False
    assert table.command(9.0).vx == pytest.approx(0.1) and table.command(-1.0).vy == pytest.approx(0.1)
    joy = ControlTable(write_table(tmp_path, "j.csv", "t,jx,jy\n0,0.2,0\n2,1.0,0\n"))
    assert joy.command(1.0).vx == pytest.approx((0.6 - DEADBAND) / (1 - DEADBAND) * V_X)  # jx interpolated, then Fig 14


def test_table_without_tail_probe_column_keeps_the_scenarios_tail_probe(tmp_path: Path) -> None:
    write_table(tmp_path, "rsd.csv", "t,rsd_vx,rsd_vy\n0,0,0\n6,0,0\n")
    scenario = load_scenario(write_scenario(tmp_path, "rsd.csv", tail_probe=True, y=0.05))
    plant = build_plant(scenario)
    plant, rec = run_scenario(scenario, source_for(scenario), duration=1.0, progress=False, plant=plant)
    h = rec.to_arrays()
    assert np.all(h["tail_probe_fy"][1:] < -100.0), "the tail probe, engaged by the scenario, pulls the tail back"


def test_steer_button_rising_edge_cycles_the_castor_mode(tmp_path: Path) -> None:
    write_table(tmp_path, "s.csv", "t,rsd_vx,rsd_vy,steer\n0,0,0,0\n1,0,0,1\n2,0,0,1\n3,0,0,0\n4,0,0,1\n6,0,0,1\n")
    h = simulate(write_scenario(tmp_path, "s.csv", castor_mode="free"), tmp_path / "out")
    # free -> lock 1 (press at 1 s; held: no further step) -> free (second press at 4 s)
    assert [h["castor_mode"][row_at(h, t)] for t in (0.5, 1.5, 2.5, 3.5, 4.5)] == [0, 1, 1, 1, 0]


def test_packaged_table_scenarios_resolve_their_tables() -> None:
    for name in ("straighten", "joystick", "probe-force"):
        scenario = load_scenario(name)
        assert scenario.control.type == "table"
        source = source_for(scenario)  # the table is found next to the packaged scenario, not in the cwd
        _, rec = run_scenario(scenario, source, duration=0.5, progress=False)
        assert len(rec.rows) == 6


# ------------------------------------------------------------------------------------------------ errors
def assert_error_names(path: Path, text: str, load, error: type[Exception], expected: list[str]) -> None:
    """Loading `text` from `path` raises `error` whose message names the file and each expected part."""
    path.write_text(text)
    with pytest.raises(error) as err:
        load(path)
    message = str(err.value)
    assert str(path) in message
    for part in expected:
        assert part in message, (part, message)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("t,rsd_vx,rsd_vy,speed\n0,0,0,1\n", ["unknown column 'speed'", "rsd"]),
        ("t,rsd_vx,rsd_vy\n0,0,0\n# note\n1,0,0\n1,0.1,0\n", ["row 5", "column 't'", "1.0 after 1.0"]),
        ("t,rsd_vx,rsd_vy\n0,0,0\n1,nan,0\n", ["row 3", "column 'rsd_vx'", "'nan'", "finite"]),
        ("t,rsd_vx,rsd_vy\n0,0,0\n1,fast,0\n", ["row 3", "column 'rsd_vx'", "'fast'", "not a number"]),
        ("t,rsd_vx,rsd_vy\n0,0\n", ["row 2", "2 values"]),
        ("time,rsd_vx,rsd_vy\n0,0,0\n", ["first column must be 't'"]),
        ("t,a,b\n0,0,0\n", ["match no control form", "rsd_vx"]),
        ("t,rsd_vx,rsd_vy\n", ["at least one data row"]),
    ],
)
def test_bad_tables_give_clear_errors(tmp_path: Path, text: str, expected: list[str]) -> None:
    assert_error_names(tmp_path / "bad.csv", text, ControlTable, ControlTableError, expected)


def test_missing_table_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ControlTableError, match=r"nope\.csv.*does not exist"):
        ControlTable(tmp_path / "nope.csv")
    scenario = write_scenario(tmp_path, "missing.csv")
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "missing.csv" in err and "does not exist" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("duration = 5.0\nspeed = 1.0\n", ["unknown key 'speed'"]),
        ("[initial]\nheadng_deg = 3.0\n", ["unknown key initial.headng_deg", "heading_deg"]),
        ('[initial]\ncastor_mode = "locked"\n', ["initial.castor_mode = 'locked'", "'free'", "'lock1'"]),
        ('[initial]\ncastor_mode = "lock0"\n', ["initial.castor_mode = 'lock0'"]),
        ("control_period = 0.1\noutput_interval = 0.15\n", ["output_interval = 0.15", "multiple of control_period"]),
        ("dt = 0.03\ncontrol_period = 0.1\n", ["control_period = 0.1", "multiple of dt = 0.03"]),
        ('[control]\ntype = "joystick"\n', ["control.type = 'joystick'", "table"]),
        ('[control]\ntype = "table"\n', ["control.table"]),
        ("duration = -1.0\n", ["duration = -1.0", "positive"]),
        ("[initial]\nx = \"far\"\n", ["initial.x = 'far'", "number"]),
        ('side_load_rolling = "eq42"\n', ["side_load_rolling = 'eq42'", "'axle'", "'quadratic'"]),
    ],
)
def test_bad_scenarios_give_clear_errors(tmp_path: Path, body: str, expected: list[str]) -> None:
    assert_error_names(tmp_path / "bad.toml", body, load_scenario, ParameterError, expected)


def test_scenario_errors_found_when_the_plant_is_built(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"castor_mode = 'lock2'.*1 lock angle"):
        build_plant(load_scenario(write_scenario(tmp_path, None, name="a", castor_mode="lock2")))
    with pytest.raises(ValueError, match=r"tire_deflections has 2 values.*4 tires"):
        build_plant(load_scenario(write_scenario(tmp_path, None, name="b", tire_deflections=[0.01, 0.0])))


def test_scenario_selects_the_side_load_rolling_resistance(tmp_path: Path) -> None:
    """Default off (the deck file's "none"); a scenario's side_load_rolling overrides it for its plant."""
    from heliman_env.model import layout as L

    default = build_plant(load_scenario(write_scenario(tmp_path, None, name="a")))
    assert default.params[0, L.P_SIDE_LOAD_MODEL] == 0.0
    for index, model in enumerate(("none", "axle", "quadratic")):
        path = write_scenario(tmp_path, None, name=f"m{index}")
        path.write_text(f'side_load_rolling = "{model}"\n' + path.read_text())
        assert build_plant(load_scenario(path)).params[0, L.P_SIDE_LOAD_MODEL] == index


# ------------------------------------------------------------------------------------------------ outputs
ISSUE_COLUMNS = ("t", "x", "y", "psi", "castor", "rsd_x", "rsd_y", "probe_fx", "probe_fy", "probe_fx_h",
                 "probe_fy_h", "joint_fx", "joint_fy", "drag_x_h", "drag_y_h")


def test_simulate_writes_history_meta_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["simulate", "steady-tow", "--out", str(out), "--duration", "2"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["history.csv", "history.png", "meta.json"]
    h = read_history(out / "history.csv")
    for col in ISSUE_COLUMNS:
        assert col in h, col
    for tire in ("main_left", "main_right", "tail_left", "tail_right"):
        for field in ("fz", "fy", "dy", "sliding"):
            assert f"{tire}_{field}" in h
    assert len(h["t"]) == 21 and h["t"] == pytest.approx(np.arange(21) * 0.1)  # one row per output step
    meta = json.loads((out / "meta.json").read_text())
    for key in ("heliman_version", "scenario", "dt", "control_period", "output_interval", "seed", "columns"):
        assert key in meta, key
    assert meta["dt"] == 0.01 and meta["scenario"]["name"] == "steady-tow"
    assert (out / "history.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    mode = os.stat(out / "history.csv").st_mode & 0o777
    assert mode == 0o666 & ~_umask(), "published files get the usual permissions, not tempfile's 0600"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_simulate_refuses_to_overwrite_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("old run")
    assert main(["simulate", "steady-tow", "--out", str(out), "--duration", "1", "--no-plot"]) == 2
    assert "--force" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "old run"
    assert main(["simulate", "steady-tow", "--out", str(out), "--duration", "1", "--no-plot", "--force"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["history.csv", "meta.json"]


def test_outputs_are_atomic_no_partial_folder_after_a_failure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import heliman_env.sim.simulate as sim

    def broken_plot(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk full while plotting")

    monkeypatch.setattr(sim, "plot_history", broken_plot)
    out = tmp_path / "run"
    with pytest.raises(RuntimeError, match="disk full"):
        main(["simulate", "steady-tow", "--out", str(out), "--duration", "1"])
    assert list(tmp_path.iterdir()) == [], "neither the run folder nor a staging folder is left behind"
    out.mkdir()
    (out / "keep.txt").write_text("old run")
    with pytest.raises(RuntimeError, match="disk full"):
        main(["simulate", "steady-tow", "--out", str(out), "--duration", "1", "--force"])
    assert [p.name for p in out.iterdir()] == ["keep.txt"], "a failed --force run leaves the old run intact"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize("video_format", ["gif", "mp4"])
def test_video_writes_an_animation(tmp_path: Path, video_format: str) -> None:
    pytest.importorskip("pygame")
    imageio = pytest.importorskip("imageio.v2")
    if video_format == "mp4":
        pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "run"
    extra = [] if video_format == "gif" else ["--video-format", "mp4"]  # GIF is the default, whatever is installed
    assert main(["simulate", "steady-tow", "--out", str(out), "--duration", "2", "--no-plot", "--video", *extra]) == 0
    videos = [p for p in out.iterdir() if p.stem == "animation"]
    assert [v.suffix for v in videos] == [f".{video_format}"]
    frames = imageio.mimread(videos[0])
    assert len(frames) == 5, "one frame every 0.5 s of the 2 s run, the first at t = 0"
    assert frames[0].shape[:2] == (480, 640) and not np.array_equal(frames[0], frames[-1])


# ------------------------------------------------------------------------------------------------ play
def test_play_session_replays_bit_for_bit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pygame = pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    from heliman_env.sim.play import run_play

    scenario = write_scenario(tmp_path, None, name="play", castor_mode="free", heading_deg=4.0)

    def key(kind: int, k: int) -> object:
        return pygame.event.Event(kind, key=k, mod=0, unicode="", scancode=0)

    down, up = pygame.KEYDOWN, pygame.KEYUP
    script = [(0.3, key(down, pygame.K_UP)), (1.0, key(down, pygame.K_LEFT)), (1.5, key(up, pygame.K_LEFT)),
              (2.0, key(down, pygame.K_s)), (2.2, key(up, pygame.K_s)),  # steer: free -> lock 1
              (2.5, key(down, pygame.K_SPACE)), (3.5, key(up, pygame.K_SPACE)),  # float
              (3.8, key(down, pygame.K_RIGHT)), (4.0, key(up, pygame.K_RIGHT)), (4.5, key(up, pygame.K_UP))]
    played = tmp_path / "played"
    assert run_play(str(scenario), str(played), duration=5.0, scripted_events=script, headless=True) == 0
    inputs = read_history(played / "inputs.csv")
    assert len(inputs["t"]) == 50 and inputs["jx"].max() == 1.0 and inputs["float_button"].sum() == 10
    replay = tmp_path / "replay"
    h_replay = simulate(scenario, replay, "--controls", str(played / "inputs.csv"), "--duration", "5")
    h_play = read_history(played / "history.csv")
    assert h_play.keys() == h_replay.keys()
    for col in h_play:
        assert np.array_equal(h_play[col], h_replay[col]), col
    assert (played / "history.csv").read_bytes() == (replay / "history.csv").read_bytes()
    assert h_play["castor_mode"][-1] == 1 and np.ptp(h_play["psi"]) > 1e-3  # the inputs did something


def test_a_video_longer_than_its_bound_is_refused_before_the_run(tmp_path: Path, capsys) -> None:
    """Frames are held until the animation is written: a 24 h scenario with --video would take 150 GB."""
    from heliman_env.cli import main

    assert main(["simulate", "steady-tow", "--video", "--duration", "86400", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--video: a 86400 s run: at most 600 s with --video" in err and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists()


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


def test_meta_records_the_effective_duration_and_the_command_line(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["simulate", "steady-tow", "--duration", "2.5", "--out", str(out), "--no-plot"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["duration"] == 2.5 and meta["duration_from"] == "--duration"
    assert meta["scenario"]["duration"] == load_scenario("steady-tow").duration  # the file's own, kept apart
    assert meta["complete"] is True and meta["rows"] == 26 and meta["simulated_time_s"] == pytest.approx(2.5)
    cli = meta["command_line"]
    assert cli["duration"] == 2.5 and cli["no_plot"] is True and cli["out"] == str(out) and cli["controls"] is None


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
