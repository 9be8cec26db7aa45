"""A run's learning curve: learning_curve.csv and .png from its fixed-suite evaluations (eval/evaluations.npz)
and its training monitor files (monitor.csv and each resumed segment's), read through agents/runs.py's checked
readers."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from heliman_env.io import atomic_file

from .runs import read_evaluations, read_monitor


def write_learning_curve(out: Path) -> None:
    """learning_curve.csv and .png from the evaluations and the training monitor files."""
    rows: list[tuple[float, float, float, float, float]] = []
    train_t: list[float] = []
    train_r: list[float] = []
    offset = 0.0
    for mon in sorted(out.glob("*monitor.csv"), key=lambda p: (p.name != "monitor.csv", p.name)):
        steps = offset
        for ret, length in read_monitor(mon):
            steps += length
            train_t.append(steps)
            train_r.append(ret)
        offset = steps
    evals = out / "eval" / "evaluations.npz"
    if evals.is_file():
        data = read_evaluations(evals)
        succ = data["successes"].mean(axis=1) if "successes" in data and data["successes"].size else None
        for k, t in enumerate(data["timesteps"]):
            mean_train = float(np.mean([r for s, r in zip(train_t, train_r) if s <= t][-100:] or [np.nan]))
            rows.append((float(t), float(data["results"][k].mean()), float(data["results"][k].std()),
                         float(succ[k]) if succ is not None else float("nan"), mean_train))
    with atomic_file(out / "learning_curve.csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["timesteps", "eval_mean_return", "eval_std_return", "eval_success_rate", "train_mean_return_100"])
        w.writerows(rows)
    import matplotlib  # lazy: only a run that has trained plots (and pyplot takes a second to import)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    if train_t:
        few = len(train_t) < 200  # a short run's few episodes drawn so that they show
        ax[0].plot(train_t, train_r, ".", alpha=0.6 if few else 0.2, ms=5 if few else 2, label="training episodes")
    if rows:
        a = np.array(rows)
        ax[0].errorbar(a[:, 0], a[:, 1], yerr=a[:, 2], fmt="o-", label="evaluation (fixed suite)")
        ax[1].plot(a[:, 0], a[:, 3], "o-")
    else:  # a short run: say why the panel is empty
        ax[1].text(0.5, 0.5, f"no evaluation in this run:\nthe first is after {_eval_freq(out)} env steps",
                   transform=ax[1].transAxes, ha="center", va="center", color="0.4")
    if not train_t:
        ax[0].text(0.5, 0.5, "no training episode ended", transform=ax[0].transAxes, ha="center", va="center",
                   color="0.4")
    ax[0].set(xlabel="env steps", ylabel="episode return", title="Return")
    if train_t or rows:
        ax[0].legend()
    ax[1].set(xlabel="env steps", ylabel="success rate", title="Evaluation success rate", ylim=(-0.05, 1.05))
    for a_ in ax:
        a_.grid(True, alpha=0.3)
    with atomic_file(out / "learning_curve.png") as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)


def _eval_freq(out: Path) -> str:
    """The run's evaluation interval (config.json's [eval] freq) as text, "[eval] freq" if unknown."""
    try:
        return f"{int(json.loads((out / 'config.json').read_text())['eval']['freq']):,}"
    except (OSError, ValueError, KeyError, TypeError):
        return "[eval] freq"
