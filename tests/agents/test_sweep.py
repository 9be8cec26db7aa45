"""agents.sweep summarize: per-seed results, IQM and stratified bootstrap intervals, and learning-curve
bands of train.py run folders made by hand with known values (agents.runs, agents.report); the sweeps
themselves (agents.trials, agents.launch) with a stand-in trainer."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from agents import sweep
from agents.launch import run_sweep
from agents.report import SUMMARY_FILES, summarise_runs
from agents.runs import SweepError, expand_runs
from agents.trials import grid_points, parse_grid, parse_seeds, plan_trials, point_name, toml_text


def make_run(folder: Path, task: str, seed: int, final_success: float | None, *, lr: float = 3e-4,
             eval_steps: tuple[int, ...] = (1000, 2000), eval_success: tuple[float, ...] = (0.0, 0.5),
             eval_returns: tuple[float, ...] = (-10.0, 5.0), final_return: float = 1.0) -> Path:
    """A train.py run folder with only the data files the summary reads. eval_success[k] is the success
    rate of evaluation k (4 episodes, so multiples of 0.25 are exact)."""
    folder.mkdir(parents=True)
    (folder / "config.json").write_text(json.dumps({"task": task, "seed": seed, "total_timesteps": eval_steps[-1],
                                                    "ppo": {"learning_rate": lr}, "source": f"{task}.toml"}))
    (folder / "eval").mkdir()
    wins = [round(4 * s) for s in eval_success]
    successes = np.array([[1.0] * k + [0.0] * (4 - k) for k in wins])
    results = np.array([[r - 1.0, r + 1.0, r, r] for r in eval_returns])  # mean r
    np.savez(folder / "eval" / "evaluations.npz", timesteps=np.array(eval_steps), results=results,
             ep_lengths=np.ones_like(results), successes=successes)
    if final_success is not None:
        (folder / "evaluation").mkdir()
        (folder / "evaluation" / "summary.json").write_text(json.dumps(
            {"success_rate": final_success, "mean_return": final_return, "peak_probe_force_kN": 5.0 + seed,
             "suite": "calm", "episodes": 100, "task": task}))
        (folder / "timing.json").write_text(json.dumps({"total_timesteps": eval_steps[-1]}))
    return folder


@pytest.fixture
def sweep_dir(tmp_path: Path) -> Path:
    runs = tmp_path / "sweep" / "runs"
    for seed, rate in enumerate((0.0, 0.5, 0.6, 0.7, 1.0)):
        make_run(runs / f"traverse-seed{seed}", "traverse", seed, rate)
    for seed in range(3):
        make_run(runs / f"straighten-seed{seed}", "straighten", seed, 1.0, eval_success=(0.25, 1.0))
    make_run(runs / "straighten-seed3", "straighten", 3, None, eval_steps=(1000,), eval_success=(0.75,),
             eval_returns=(0.0,))  # killed before its final evaluation
    return tmp_path / "sweep"


def test_per_seed_results_iqm_and_intervals_against_hand_values(sweep_dir: Path) -> None:
    s = summarise_runs(expand_runs([sweep_dir]))
    assert len(s["runs"]) == 9
    by_name = {r["name"]: r for r in s["runs"]}
    assert by_name["traverse-seed2"]["final_success_rate"] == 0.6 and by_name["traverse-seed2"]["seed"] == 2
    assert by_name["straighten-seed3"]["status"] == "incomplete"
    assert by_name["straighten-seed3"]["final_success_rate"] is None
    assert by_name["straighten-seed3"]["last_eval_success_rate"] == 0.75
    (g,) = s["groups"]
    trav = g["tasks"]["traverse"]["final_success_rate"]
    # five values: int(1.25) = 1 dropped from each end -> mean(0.5, 0.6, 0.7)
    assert trav["n"] == 5 and trav["iqm"] == pytest.approx(0.6) and trav["mean"] == pytest.approx(0.56)
    assert 0.0 <= trav["ci_low"] < 0.6 < trav["ci_high"] <= 1.0
    assert sorted(trav["values"]) == [0.0, 0.5, 0.6, 0.7, 1.0]
    strt = g["tasks"]["straighten"]["final_success_rate"]  # the killed run has no final result: n = 3
    assert strt["n"] == 3 and strt["iqm"] == strt["ci_low"] == strt["ci_high"] == 1.0
    assert g["tasks"]["straighten"]["seeds"] == [0, 1, 2, 3]
    pooled = g["across_tasks"]["final_success_rate"]
    # eight values 0, .5, .6, .7, 1, 1, 1, 1: two dropped from each end -> mean(.6, .7, 1, 1)
    assert pooled["n"] == 8 and pooled["iqm"] == pytest.approx(0.825)
    assert pooled["ci_low"] <= 0.825 <= pooled["ci_high"] and pooled["tasks"] == ["straighten", "traverse"]
    # the last evaluation's success rate pools all nine runs (the killed one has an evaluation)
    assert g["across_tasks"]["last_eval_success_rate"]["n"] == 9
    assert g["tasks"]["traverse"]["last_eval_mean_return"]["iqm"] == pytest.approx(5.0)


def test_curve_bands_use_the_runs_that_reached_each_step(sweep_dir: Path) -> None:
    s = summarise_runs(expand_runs([sweep_dir]))
    band = s["groups"][0]["curves"]["straighten"]["success_rate"]
    assert band["timesteps"] == [1000.0, 2000.0]
    # at 1000 steps: three runs at 0.25 and the killed one at 0.75; at 2000 only the three at 1.0
    assert band["n"] == [4, 3]
    assert band["mean"] == pytest.approx([(3 * 0.25 + 0.75) / 4, 1.0])
    assert band["low"][1] == band["high"][1] == 1.0
    assert 0.25 <= band["low"][0] <= band["mean"][0] <= band["high"][0] <= 0.75
    ret = s["groups"][0]["curves"]["traverse"]["mean_return"]
    assert ret["mean"] == pytest.approx([-10.0, 5.0]) and ret["low"] == pytest.approx([-10.0, 5.0])


def test_group_by_a_config_key_splits_the_runs(tmp_path: Path) -> None:
    runs = [make_run(tmp_path / f"r{k}", "traverse", k % 2, 0.25 * k, lr=1e-4 if k < 2 else 3e-4) for k in range(4)]
    s = summarise_runs(runs, ["ppo.learning_rate"])
    labels = {g["label"]: g["tasks"]["traverse"]["final_success_rate"]["mean"] for g in s["groups"]}
    assert labels == {"ppo.learning_rate=0.0001": pytest.approx(0.125),
                      "ppo.learning_rate=0.0003": pytest.approx(0.625)}
    with pytest.raises(SweepError, match=r"--group-by 'ppo\.nope'.*top-level keys"):
        summarise_runs(runs, ["ppo.nope"])


def test_command_line_writes_the_summary_in_place_and_refuses_to_overwrite(sweep_dir: Path, capsys) -> None:
    assert sweep.main(["summarize", str(sweep_dir)]) == 0
    for name in SUMMARY_FILES:
        assert (sweep_dir / name).is_file(), name
    assert (sweep_dir / "learning_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((sweep_dir / "summary.json").read_text())
    assert data["groups"][0]["tasks"]["traverse"]["final_success_rate"]["iqm"] == pytest.approx(0.6)
    md = (sweep_dir / "summary.md").read_text()
    assert "| traverse-seed2 | traverse | 2 | complete |" in md
    assert "| traverse | 0, 1, 2, 3, 4 | final success rate | 5 | 0.56 | 0.60 | [" in md
    capsys.readouterr()
    assert sweep.main(["summarize", str(sweep_dir)]) == 2
    assert "summary.json exists: use --force" in capsys.readouterr().err
    assert sweep.main(["summarize", str(sweep_dir), "--force"]) == 0


def test_bad_inputs_are_one_line_errors(tmp_path: Path, capsys) -> None:
    run = make_run(tmp_path / "r0", "traverse", 0, 1.0)
    cases = [
        (["summarize", str(tmp_path / "missing"), "--out", str(tmp_path / "s")], "does not exist"),
        (["summarize", str(tmp_path), "--out", str(tmp_path / "s")], "neither a train.py run folder"),
        (["summarize", str(run)], "--out: give the summary folder"),
        (["summarize", str(run), str(run), "--out", str(tmp_path / "s")], "given twice"),
    ]
    for argv, message in cases:
        assert sweep.main(argv) == 2, argv
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err


# ---- sweeps (train.py --seeds / --grid), with a stand-in trainer that writes known numbers ---------------

FAKE = Path(__file__).parent / "fake_trainer.py"
BASE = ["--task", "traverse", "--total-timesteps", "1024"]


def calls(run: Path) -> list[str]:
    return (run / "calls.txt").read_text().splitlines()


def test_serial_sweep_over_seeds_and_a_grid_then_resume(tmp_path: Path) -> None:
    import train

    out = tmp_path / "sweep"
    grid = parse_grid(["ppo.learning_rate=1e-4,3e-4"])
    argv = [*BASE, "--seeds", "0,1", "--grid", "ppo.learning_rate=1e-4,3e-4", "--out", str(out)]
    kw = {"task": "traverse", "seeds": [0, 1], "out": out, "trainer": [str(FAKE)], "passthrough": argv,
          "grid": grid, "validate": train.parse_args, "echo": lambda _m: None}
    s = run_sweep(**kw)
    names = sorted(p.name for p in (out / "runs").iterdir())
    assert names == ["traverse-learning_rate=0.0001-seed0", "traverse-learning_rate=0.0001-seed1",
                     "traverse-learning_rate=0.0003-seed0", "traverse-learning_rate=0.0003-seed1"]
    from agents.config import default_config_path
    from agents.trials import tomllib

    made = tomllib.loads((out / "configs" / "learning_rate=0.0001.toml").read_text())
    base = tomllib.loads(default_config_path("traverse").read_text())
    assert made == {**base, "ppo": {**base.get("ppo", {}), "learning_rate": 1e-4}}
    run = out / "runs" / names[0]
    assert calls(run) == ["resume=False threads=1 torch_threads=1 plant_threads=1"]  # one CPU's share of threads
    # grouped by the grid's key; final success rate = seed / 10 + 1000 x learning rate
    means = {g["label"]: g["tasks"]["traverse"]["final_success_rate"]["mean"] for g in s["groups"]}
    assert means == {"ppo.learning_rate=0.0001": pytest.approx(0.15), "ppo.learning_rate=0.0003": pytest.approx(0.35)}
    for name in (*SUMMARY_FILES, "sweep.json"):
        assert (out / name).is_file(), name
    # a sweep folder is not overwritten; resume runs what is unfinished, from its checkpoint
    with pytest.raises(SweepError, match="use --resume to finish it"):
        run_sweep(**kw)
    with pytest.raises(SweepError, match="the trials differ"):
        run_sweep(**{**kw, "seeds": [0, 1, 2]}, resume=True)
    (out / "runs" / names[3] / "timing.json").unlink()  # as if killed after its first checkpoint
    run_sweep(**kw, resume=True)
    assert calls(out / "runs" / names[3])[-1].startswith("resume=True")
    assert len(calls(out / "runs" / names[3])) == 2 and len(calls(run)) == 1


def test_grid_forms_and_the_config_file_they_make(tmp_path: Path) -> None:
    f = tmp_path / "grid.toml"
    f.write_text('[grid]\n"ppo.net_arch" = [[64, 64], [128]]\nconfig = ["a.toml", "b.toml"]\n')
    grid = parse_grid([str(f), "ppo.n_steps=256,512", "ppo.activation=tanh,relu"])
    assert grid == {"ppo.net_arch": [[64, 64], [128]], "config": ["a.toml", "b.toml"], "ppo.n_steps": [256, 512],
                    "ppo.activation": ["tanh", "relu"]}
    assert len(grid_points({"a.x": [1, 2], "b.y": [3, 4, 5]})) == 6 and grid_points({}) == [{}]
    assert point_name({"ppo.learning_rate": 1e-4, "config": "agents/configs/t_r.toml"}) == \
        "learning_rate=0.0001_config=t_r"
    data = {"ppo": {"learning_rate": 1e-4, "net_arch": [64, 64], "activation": "tanh"},
            "normalize": {"norm_obs": True}}
    from agents.trials import tomllib

    assert tomllib.loads(toml_text(data)) == data
    assert parse_seeds("0-2,7") == [0, 1, 2, 7]
    for bad, message in (("x", "expected integers"), ("1,1", "each seed once")):
        with pytest.raises(SweepError, match=message):
            parse_seeds(bad)
    for bad, message in ((["lr=1"], "SECTION.KEY"), (["nope"], "KEY=V1,V2"), ([str(tmp_path / "x.toml")], "no such")):
        with pytest.raises(SweepError, match=message):
            parse_grid(bad)
    with pytest.raises(SweepError, match=r"ppo\.gamma = 2\.0: must be in \(0, 1\]"):
        plan_trials(task="traverse", seeds=[0], grid={"ppo.gamma": [2.0]}, base_config=None,
                          sweep=tmp_path / "s", passthrough=BASE, threads=1)


def test_train_py_sweep_options_are_checked(tmp_path: Path, capsys, monkeypatch) -> None:
    import train

    out = str(tmp_path / "s")
    for argv, message in (
        ([*BASE, "--seeds", "0,1", "--seed", "3", "--out", out], "--seed: a sweep takes --seeds"),
        ([*BASE, "--seeds", "0,0", "--out", out], "give each seed once"),
        ([*BASE, "--seeds", "0", "--grid", "ppo.nope=1,2", "--out", out], "unknown key ppo.nope"),
        ([*BASE, "--seeds", "0", "--cpus-per-trial", "0", "--out", out], "--cpus-per-trial 0"),
        ([*BASE, "--seeds", "0", "--cpus-per-trial", "1000000", "--out", out], "an integer from 1 to 256"),
    ):
        assert train.main(argv) == 2, argv
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    with pytest.raises(SystemExit):
        train.main([*BASE, "--ray", "--out", out])
    assert "--ray: runs a sweep" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        train.main([*BASE, "--cpus-per-trial=2", "--out", out])
    assert "--cpus-per-trial: runs a sweep" in capsys.readouterr().err
    with monkeypatch.context() as m:  # without Ray: one line naming the extra, before anything is written
        m.setitem(sys.modules, "ray", None)
        assert train.main([*BASE, "--seeds", "0", "--ray", "--out", out]) == 2
        err = capsys.readouterr().err
        assert "Ray Tune is not installed" in err and "heliman-gym[ray]" in err and err.count("\n") == 1, err
    # a seed out of train.py's range is refused with the list, before it is expanded (0-100000000 too)
    assert train.main([*BASE, "--seeds", "0,200", "--out", out]) == 2
    assert "'200': seeds from 0 to 99" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # a trial's own arguments are checked by train.py before anything runs
        train.main([*BASE, "--seeds", "0", "--n-envs", "0", "--out", out])
    assert "--n-envs 0: must be at least 1" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


@pytest.mark.ray
@pytest.mark.xdist_group("ray")
def test_ray_tune_sweep_resumes_after_the_driver_is_killed(tmp_path: Path, ray_local) -> None:
    """Two trials on the local Ray instance: seed 0 finishes, seed 1 hangs after its first checkpoint; the
    driver is killed (and with it the trials' training processes), then the sweep is resumed by Tune's
    experiment restore: seed 1 continues from its checkpoint, seed 0 is not trained again."""
    import signal
    import subprocess
    import sys
    import time

    from tests import ROOT

    out = tmp_path / "sweep"
    (tmp_path / "hang_seed").write_text("1")
    address = ray_local.get_runtime_context().gcs_address
    kw = {"task": "traverse", "seeds": [0, 1], "out": out, "trainer": [str(FAKE)], "passthrough": BASE,
          "ray_address": address}
    code = f"from agents import launch; launch.run_sweep(**{kw!r})".replace("PosixPath", "str")
    driver = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    runs = out / "runs"
    try:
        deadline = time.monotonic() + 240  # Ray and the first trial start slowly on a loaded machine
        while not ((runs / "traverse-seed0" / "timing.json").is_file() and (runs / "traverse-seed1" / "pid").is_file()):
            assert driver.poll() is None and time.monotonic() < deadline, "the sweep did not get going"
            time.sleep(0.2)
        time.sleep(1.0)  # Tune records the finished trial
    finally:
        driver.send_signal(signal.SIGKILL)
        driver.wait()
    hung = int((runs / "traverse-seed1" / "pid").read_text())
    deadline = time.monotonic() + 30
    while _alive(hung):
        assert time.monotonic() < deadline, "the killed sweep's training process is still running"
        time.sleep(0.2)
    assert (out / "tune").is_dir() and not (out / "summary.json").exists()
    s = run_sweep(**kw, resume=True)
    assert calls(runs / "traverse-seed0") == ["resume=False threads=1 torch_threads=1 plant_threads=1"]
    assert [c.split()[0] for c in calls(runs / "traverse-seed1")] == ["resume=False", "resume=True"]
    assert json.loads((runs / "traverse-seed1" / "timing.json").read_text())["resumed_from"] == 512
    final = s["groups"][0]["tasks"]["traverse"]["final_success_rate"]
    assert sorted(final["values"]) == pytest.approx([0.3, 0.4])  # seed / 10 + 1000 x 3e-4
    assert json.loads((out / "sweep.json").read_text())["executor"].startswith("Ray Tune")


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (dead, not yet reaped) counts as ended
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False
