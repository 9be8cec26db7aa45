"""The multi-seed PPO results of docs/training.md from run folders and benchmark folders (a study, not a test).

Reads, per task and seed, the train.py run folder RUNS/TASK-sSEED (timing.json, eval/evaluations.npz,
eval/clock.csv) and the `heliman bench` folders BENCH/TASK-sSEED-SUITE/summary.json of its final model on
the benchmark suites (v4: calm, windy, sea_state), and optionally the baselines' bench folders
BASELINES/CONTROLLER-TASK-SUITE. Writes OUT/ppo_campaign.md (per-seed table; per task and suite the IQM
across seeds, with its 95 % stratified-bootstrap interval, of success, safe success, peak and mean
per-episode peak probe force and mean return; time to 95 %; the comparison with the baselines),
OUT/ppo_campaign.json and OUT/learning_curves.png (mean evaluation success across seeds with the 95 %
bootstrap interval of the mean as a band; agents/stats.py).

The time to 95 % is the wall time of the run at its first training-side evaluation (train.py's fixed
scenarios: 32 episodes of the training conditions, deterministic policy) with a success rate of at least
0.95; the benchmark suites are never used to select or stop a model.

    python benchmarks/ppo_campaign.py --runs runs/campaign --bench runs/campaign-bench \\
        --baselines runs/baselines --out runs/campaign-report
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.runs import read_curve  # noqa: E402
from agents.stats import aggregate, mean_band  # noqa: E402


def campaign_tasks() -> list[str]:
    """The tasks of the campaign: every registered task (the registry's, at the time of the call)."""
    from heliman_env.envs.registry import task_names

    return task_names()

SUITES = ("calm", "windy", "sea_state")
METRICS = ("success_rate", "safe_success_rate", "peak_probe_force_kN", "mean_peak_probe_force_kN", "mean_return",
           "mean_time_s")
"""What each seed's row keeps of a bench summary, and what the IQMs are taken of."""
THRESHOLD = 0.95


def _json(path: Path) -> dict[str, Any] | None:
    return json.loads(path.read_text()) if path.is_file() else None


def read_seed(runs: Path, bench: Path, task: str, seed: int) -> dict[str, Any] | None:
    """One seed's row: benchmark results per suite, training time split, time to the threshold."""
    run = runs / f"{task}-s{seed}"
    if not (run / "config.json").is_file():
        return None
    row: dict[str, Any] = {"task": task, "seed": seed, "run": str(run)}
    timing = _json(run / "timing.json")
    if timing:
        # a resumed run's timing.json nests its earlier segments: the times are summed over them
        segments = []
        seg: dict[str, Any] | None = timing
        while seg:
            segments.append(seg)
            seg = seg.get("previous_segments")
        row.update({k: sum(float(g.get(k) or 0.0) for g in segments) for k in ("wall_s", "env_s", "learner_s",
                                                                                  "eval_s")})
        row["total_timesteps"] = timing.get("total_timesteps")
        row["segments"] = len(segments)
        row["steps_per_s"] = (sum(g.get("env_steps", 0) for g in segments) / row["wall_s"]) if row["wall_s"] else None
    curve = read_curve(run)
    if curve is not None:
        steps, success = curve["timesteps"], curve["success_rate"]
        row["curve"] = {"timesteps": steps.tolist(), "success_rate": success.tolist()}
        hit = np.flatnonzero(success >= THRESHOLD)
        row["steps_to_95"] = int(steps[hit[0]]) if hit.size else None
        clock = run / "eval" / "clock.csv"
        if hit.size and clock.is_file():
            with clock.open() as f:
                wall = {int(float(r["timesteps"])): float(r["wall_s"]) for r in csv.DictReader(f)}
            row["wall_to_95_s"] = wall.get(int(steps[hit[0]]))
    for suite in SUITES:
        s = _json(bench / f"{task}-s{seed}-{suite}" / "summary.json")
        if s:
            row[suite] = {**{k: s.get(k) for k in METRICS}, "failures": s["failures"]}
    return row


def baseline_rows(baselines: Path | None) -> list[dict[str, Any]]:
    rows = []
    if baselines is None:
        return rows
    for summary in sorted(baselines.glob("*/summary.json")):
        s = json.loads(summary.read_text())
        name = s["controller"]
        name = f"PPO+PID residual ({Path(name[4:]).name})" if name.startswith("ppo:") else name.upper()
        rows.append({"controller": name, "task": s["task"], "suite": s["suite"], **{k: s.get(k) for k in METRICS}})
    return rows


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per task and suite and metric: the seeds' values, their IQM, its stratified-bootstrap interval, min and
    max; and across tasks (stratified by task) the success of each suite."""
    out: dict[str, Any] = {}
    for task in campaign_tasks():
        task_rows = [r for r in rows if r["task"] == task]
        for suite in SUITES:
            entry = {}
            for metric in METRICS:
                vals = [r[suite][metric] for r in task_rows if suite in r and r[suite].get(metric) is not None]
                if vals:
                    entry[metric] = {**aggregate(vals), "min": min(vals), "max": max(vals)}
            if entry:
                out[f"{task}/{suite}"] = entry
    for suite in SUITES:
        for metric in ("success_rate", "safe_success_rate"):
            strata = {t: [r[suite][metric] for r in rows if r["task"] == t and suite in r] for t in campaign_tasks()}
            strata = {t: v for t, v in strata.items() if v}
            if strata:
                out.setdefault(f"all/{suite}", {})[metric] = aggregate(strata)
    return out


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _num(x: float | None, fmt: str = "{:.1f}") -> str:
    return "-" if x is None else fmt.format(x)


def _cell(entry: dict[str, Any], metric: str) -> str:
    s = entry.get(metric)
    if s is None:
        return "-"
    f = _pct if metric.endswith("rate") else (lambda x: _num(x, "{:.2f}") if metric == "mean_return" else _num(x))
    return f"{f(s['iqm'])} ({f(s['ci_low'])} - {f(s['ci_high'])})"


def markdown(rows: list[dict[str, Any]], summary: dict[str, Any], base: list[dict[str, Any]]) -> str:
    head = " | ".join(f"{c} success / safe" for c in SUITES)
    peaks = " | ".join(f"{c} peak / mean peak (kN)" for c in SUITES)
    lines = ["## Per seed (final models, 100 benchmark episodes per suite, deterministic policy)", "",
             f"| task | seed | {head} | {peaks} | steps to 95 % | wall to 95 % (min) | total steps | wall (min) "
             "| env / learner / eval (min) |", "|---|---|" + "---|" * (2 * len(SUITES) + 5)]
    for r in rows:
        split = "/".join(_num(r.get(k) and r[k] / 60) for k in ("env_s", "learner_s", "eval_s"))
        cond = [r.get(c, {}) for c in SUITES]
        lines.append(
            f"| {r['task']} | {r['seed']} | "
            + " | ".join(f"{_pct(c.get('success_rate'))} / {_pct(c.get('safe_success_rate'))}" for c in cond) + " | "
            + " | ".join(f"{_num(c.get('peak_probe_force_kN'))} / {_num(c.get('mean_peak_probe_force_kN'))}"
                         for c in cond)
            + f" | {_num(r.get('steps_to_95') and r['steps_to_95'] / 1e6, '{:.2f} M')} "
            f"| {_num(r.get('wall_to_95_s') and r['wall_to_95_s'] / 60)} "
            f"| {_num(r.get('total_timesteps') and r['total_timesteps'] / 1e6, '{:.2f} M')} "
            f"| {_num(r.get('wall_s') and r['wall_s'] / 60)} | {split} |")
    lines += ["", "## Across seeds (IQM and its 95 % stratified-bootstrap interval)", "",
              "| task / suite | seeds | success | safe success | peak (kN) | mean peak (kN) | mean return | success "
              "min - max |", "|---|---|---|---|---|---|---|---|"]
    for key, entry in summary.items():
        succ = entry.get("success_rate", {})
        spread = f"{_pct(succ['min'])} - {_pct(succ['max'])}" if "min" in succ else "-"
        lines.append(f"| {key} | {succ.get('n', '-')} | " + " | ".join(
            _cell(entry, m) for m in METRICS[:5]) + f" | {spread} |")
    if base:
        lines += ["", "## Against the baselines (same suites, 100 episodes)", "",
                  "| task / suite | controller | success | safe success | peak probe force (kN) "
                  "| mean peak per episode (kN) | mean return | mean time (s) |", "|---|---|---|---|---|---|---|---|"]
        for task in campaign_tasks():
            for suite in SUITES:
                for b in base:
                    if b["task"] == task and b["suite"] == suite:
                        lines.append(f"| {task} / {suite} | {b['controller']} | {_pct(b['success_rate'])} "
                                     f"| {_pct(b.get('safe_success_rate'))} | {_num(b['peak_probe_force_kN'])} "
                                     f"| {_num(b['mean_peak_probe_force_kN'])} "
                                     f"| {_num(b.get('mean_return'), '{:.2f}')} "
                                     f"| {_num(b['mean_time_s'], '{:.0f}')} |")
                entry = summary.get(f"{task}/{suite}")
                if entry:
                    lines.append(f"| {task} / {suite} | PPO ({entry['success_rate']['n']} seeds: IQM) | "
                                 + " | ".join(_cell(entry, m) for m in METRICS) + " |")
    return "\n".join(lines) + "\n"


def plot(rows: list[dict[str, Any]], path: Path) -> dict[str, Any]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bands = {}
    fig, axes = plt.subplots(1, len(campaign_tasks()), figsize=(4.2 * len(campaign_tasks()), 3.4), sharey=True)
    for ax, task in zip(axes, campaign_tasks(), strict=True):
        curves = [r["curve"] for r in rows if r["task"] == task and "curve" in r]
        if not curves:
            continue
        band = bands[task] = mean_band([{k: np.asarray(v) for k, v in c.items()} for c in curves], "success_rate")
        t = np.asarray(band["timesteps"]) / 1e6
        for c in curves:
            ax.plot(np.asarray(c["timesteps"]) / 1e6, c["success_rate"], color="0.75", lw=0.8)
        ax.fill_between(t, band["low"], band["high"], alpha=0.3, label="95 % interval of the mean")
        ax.plot(t, band["mean"], lw=2, label=f"mean of {len(curves)} seeds")
        ax.axhline(THRESHOLD, color="k", ls=":", lw=0.8)
        ax.set(title=task, xlabel="env steps (M)")
    axes[0].set_ylabel("training-side evaluation success")
    axes[0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return bands


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=Path, required=True, help="folder of train.py runs named TASK-sSEED")
    p.add_argument("--bench", type=Path, required=True, help="folder of bench outputs named TASK-sSEED-SUITE")
    p.add_argument("--baselines", type=Path, help="folder of bench outputs of the controllers to compare with "
                   "(any folder names: PID, LQR, residual agents)")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    from heliman_env.io import atomic_file, write_json

    rows = [r for t in campaign_tasks() for s in range(args.seeds) if (r := read_seed(args.runs, args.bench, t, s))]
    if not rows:
        p.error(f"--runs {args.runs}: no run folders named TASK-sSEED")
    summary = summarise(rows)
    base = baseline_rows(args.baselines)
    args.out.mkdir(parents=True, exist_ok=True)
    bands = plot(rows, args.out / "learning_curves.png")
    text = markdown(rows, summary, base)
    with atomic_file(args.out / "ppo_campaign.md") as tmp:
        tmp.write_text(text)
    write_json(args.out / "ppo_campaign.json", {"rows": rows, "summary": summary, "baselines": base,
                                                "bands": bands})
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
