"""The campaign report (benchmarks/ppo_campaign.py) on a resumed run: the times of its segments are
summed, and the time to 95 % is read from eval/clock.csv at the first evaluation reaching it."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np

from tests import ROOT

_spec = importlib.util.spec_from_file_location("ppo_campaign", ROOT / "benchmarks" / "ppo_campaign.py")
PC = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(PC)


def test_a_resumed_runs_segments_are_summed(tmp_path: Path) -> None:
    run = tmp_path / "runs" / "straighten-s1"
    (run / "eval").mkdir(parents=True)
    (run / "config.json").write_text("{}")
    first = {"wall_s": 100.0, "env_s": 70.0, "learner_s": 25.0, "eval_s": 5.0, "env_steps": 4000,
             "total_timesteps": 4000, "resumed_from": 0}
    second = {"wall_s": 60.0, "env_s": 40.0, "learner_s": 17.0, "eval_s": 3.0, "env_steps": 3000,
              "total_timesteps": 6000, "resumed_from": 3000, "previous_segments": first}
    (run / "timing.json").write_text(json.dumps(second))
    steps = np.array([1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0])
    successes = np.array([[0, 0], [0, 1], [1, 0], [1, 1], [1, 1], [1, 1]], dtype=float)
    np.savez(run / "eval" / "evaluations.npz", timesteps=steps, results=np.zeros((6, 2)), ep_lengths=np.ones((6, 2)),
             successes=successes)
    # the clock goes on across the resume (agents/training.py): the second segment from the 3000-step row
    (run / "eval" / "clock.csv").write_text(
        "timesteps,wall_s,eval_s\n1000,25,1\n2000,50,2\n3000,75,3\n4000,95,4\n5000,115,5\n6000,135,6\n")
    row = PC.read_seed(tmp_path / "runs", tmp_path / "bench", "straighten", 1)
    assert row["segments"] == 2 and row["total_timesteps"] == 6000
    assert (row["wall_s"], row["env_s"], row["learner_s"], row["eval_s"]) == (160.0, 110.0, 42.0, 8.0)
    assert row["steps_per_s"] == 7000 / 160.0
    assert row["steps_to_95"] == 4000 and row["wall_to_95_s"] == 95.0


def _summary(success: float, safe: float, peak: float) -> dict:
    return {"success_rate": success, "safe_success_rate": safe, "peak_probe_force_kN": peak,
            "mean_peak_probe_force_kN": peak - 2.0, "mean_return": 50.0 * success, "mean_time_s": 75.0,
            "failures": {}}


def test_the_report_takes_the_iqm_of_every_metric_per_suite(tmp_path: Path) -> None:
    """Five seeds' bench summaries on the three v4 suites: the IQM of each metric (agents/stats.py drops
    int(0.25 n) values at each end: of five, the mean of the middle three), and a column pair per suite."""
    runs, bench = tmp_path / "runs", tmp_path / "bench"
    peaks = [10.0, 12.0, 14.0, 16.0, 30.0]
    for seed, peak in enumerate(peaks):
        (runs / f"traverse-s{seed}").mkdir(parents=True)
        (runs / f"traverse-s{seed}" / "config.json").write_text("{}")
        for suite in PC.SUITES:
            folder = bench / f"traverse-s{seed}-{suite}"
            folder.mkdir(parents=True)
            (folder / "summary.json").write_text(json.dumps(_summary(1.0, 0.8, peak)))
    rows = [PC.read_seed(runs, bench, "traverse", s) for s in range(5)]
    summary = PC.summarise(rows)
    assert summary["traverse/sea_state"]["peak_probe_force_kN"]["iqm"] == (12.0 + 14.0 + 16.0) / 3  # 30 dropped
    assert abs(summary["traverse/windy"]["safe_success_rate"]["iqm"] - 0.8) < 1e-12
    text = PC.markdown(rows, summary, [])
    assert "sea_state success / safe" in text and "| traverse | 4 | 100 % / 80 % |" in text
