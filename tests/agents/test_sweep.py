"""agents.sweep summarize: per-seed results, IQM and stratified bootstrap intervals, and learning-curve
bands of train.py run folders made by hand with known values."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents import sweep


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
    s = sweep.summarise_runs(sweep.expand_runs([sweep_dir]))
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
    s = sweep.summarise_runs(sweep.expand_runs([sweep_dir]))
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
    s = sweep.summarise_runs(runs, ["ppo.learning_rate"])
    labels = {g["label"]: g["tasks"]["traverse"]["final_success_rate"]["mean"] for g in s["groups"]}
    assert labels == {"ppo.learning_rate=0.0001": pytest.approx(0.125),
                      "ppo.learning_rate=0.0003": pytest.approx(0.625)}
    with pytest.raises(sweep.SweepError, match=r"--group-by 'ppo\.nope'.*top-level keys"):
        sweep.summarise_runs(runs, ["ppo.nope"])


def test_command_line_writes_the_summary_in_place_and_refuses_to_overwrite(sweep_dir: Path, capsys) -> None:
    assert sweep.main(["summarize", str(sweep_dir)]) == 0
    for name in sweep.SUMMARY_FILES:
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
