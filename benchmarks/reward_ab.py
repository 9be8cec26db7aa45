"""The reward A/B of docs/training.md ("The v2 reward"): plain PPO trained on a v2 task with the reward's
load terms reweighted, every variant scored on the validation scenarios (agents/suites/validation_v2.toml,
never a benchmark suite) beside PID, MPC and the zero controller (a study, not a test).

Per variant and seed: `train.py` with the task's shipped config and [env] reward_weights set to the
variant's (written to OUT/configs/VARIANT.toml), then `heliman bench` of the final model on the validation
conditions. Runs and bench folders already complete are kept, a killed run is resumed, so the study can be
stopped and started again. Writes OUT/reward_ab.md and OUT/reward_ab.json: per variant and condition the
success, safe success, peak and mean per-episode peak probe force and mean return, and per variant the
training wall time.

    python benchmarks/reward_ab.py --task traverse --variants v1_terms,default,peak_100 --seeds 0 \\
        --steps 2000000 --episodes 50 --parallel 2 --out runs/reward-ab
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import tomllib

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "agents" / "suites" / "validation_v2.toml"
CONDITIONS = ("calm", "windy", "sea_state")
BASELINES = ("pid", "mpc", "zero")

VARIANTS: dict[str, dict[str, float]] = {
    "v1_terms": {"peak_force": 0.0, "safe_success": 0.0},  # v1's load terms alone (force above 70 % only)
    "default": {},  # the v2 reward as declared (peak_force 40, safe_success 25)
    "no_bonus": {"safe_success": 0.0},
    "peak_100": {"peak_force": 100.0},
    "peak_100_bonus_50": {"peak_force": 100.0, "safe_success": 50.0},
    "ramp_1m": {},  # the declared reward, its load terms ramped in over the first 1 M steps (SCHEDULES)
    "ramp_half_1m": {},  # ... from half their weights
}
"""Reward weights of each variant (terms of the v2 tasks' reward, envs/terms.py HANDLING_REWARD_V2)."""

SCHEDULES: dict[str, dict[str, object]] = {
    "ramp_1m": {"enabled": True, "terms": ["peak_force", "safe_success"], "start": 0, "end": 1_000_000,
                "initial": 0.0},
    "ramp_half_1m": {"enabled": True, "terms": ["peak_force", "safe_success"], "start": 0, "end": 1_000_000,
                     "initial": 0.5},
}
"""The variants with a training-side reward schedule ([reward_schedule], agents/callbacks.py)."""


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return repr(v)


def variant_config(task: str, weights: dict[str, float], schedule: dict[str, object] | None = None) -> str:
    """The task's shipped PPO config with [env] reward_weights (and a [reward_schedule]), as TOML text."""
    data = tomllib.loads((ROOT / "agents" / "configs" / f"{task}.toml").read_text())
    data.setdefault("env", {})["reward_weights"] = dict(weights)
    if schedule:
        data["reward_schedule"] = dict(schedule)
    lines = [f"# reward A/B variant of agents/configs/{task}.toml (benchmarks/reward_ab.py)"]
    for section, values in data.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def run(cmd: list[str], log: Path) -> None:
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a") as fh:
        fh.write("$ " + " ".join(cmd) + "\n")
        fh.flush()
        done = subprocess.run(cmd, cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        raise SystemExit(f"reward_ab: {' '.join(cmd)} failed ({done.returncode}); see {log}")


def train(task: str, variant: str, seed: int, steps: int, out: Path) -> Path:
    folder = out / "runs" / f"{variant}-s{seed}"
    if (folder / "policy.pt").is_file() and _trained(folder, steps):
        return folder
    cmd = [sys.executable, "train.py", "--task", task, "--config", str(out / "configs" / f"{variant}.toml"),
           "--total-timesteps", str(steps), "--seed", str(seed), "--torch-threads", "1", "--plant-threads", "1",
           "--no-final-eval", "--out", str(folder)]
    if (folder / "checkpoints").is_dir():
        cmd.append("--resume")
    run(cmd, out / "logs" / f"train-{variant}-s{seed}.log")
    return folder


def _trained(folder: Path, steps: int) -> bool:
    timing = folder / "timing.json"
    return timing.is_file() and json.loads(timing.read_text()).get("total_timesteps", 0) >= steps


def training_wall(timing: dict[str, Any]) -> float | None:
    """A run's training wall time (s), its resumed segments (timing.json's nested previous_segments) summed;
    None for a run resumed after a kill (the killed segment recorded no timing)."""
    total = 0.0
    while isinstance(timing, dict):
        total += float(timing.get("wall_s", 0.0))
        previous = timing.get("previous_segments")
        if timing.get("resumed_from") and not isinstance(previous, dict):
            return None
        timing = previous
    return total


def bench(task: str, controller: str, name: str, episodes: int, out: Path) -> dict[str, dict[str, Any]]:
    """summary.json of each validation condition of `controller`, benched into OUT/bench/NAME."""
    folder = out / "bench" / name
    results = {}
    for condition in CONDITIONS:
        sub = folder / condition
        if not (sub / "summary.json").is_file():
            run([sys.executable, "-m", "heliman_env.cli", "bench", "--task", task, "--controller", controller,
                 "--suite", condition, "--suite-version", str(VALIDATION), "--episodes", str(episodes),
                 "--out", str(sub), "--force", "--no-plot", "--no-progress"], out / "logs" / f"bench-{name}.log")
        results[condition] = json.loads((sub / "summary.json").read_text())
    return results


ROW_KEYS = ("success_rate", "safe_success_rate", "peak_probe_force_kN", "mean_peak_probe_force_kN", "mean_return",
            "mean_time_s")


def row(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: summary.get(k) for k in ROW_KEYS}


def markdown(task: str, table: dict[str, dict[str, Any]], episodes: int, steps: int, seeds: list[int]) -> str:
    lines = [f"# Reward A/B on {task} (validation scenarios, {episodes} per condition; PPO {steps:,} env steps, "
             f"seeds {', '.join(map(str, seeds))})", "",
             "| controller | weights | condition | success | safe success | peak (kN) | mean peak (kN) | "
             "mean return | mean time (s) | train wall (min) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, entry in table.items():
        for condition, r in entry["conditions"].items():
            wall = entry.get("wall_min")
            time_s = "-" if r["mean_time_s"] is None else f"{r['mean_time_s']:.1f}"
            lines.append(
                f"| {name} | {entry.get('weights', '-')} | {condition} | {r['success_rate']:.0%} | "
                f"{r['safe_success_rate']:.0%} | {r['peak_probe_force_kN']:.1f} | "
                f"{r['mean_peak_probe_force_kN']:.1f} | {r['mean_return']:.2f} | {time_s} | "
                f"{'-' if wall is None else f'{wall:.1f}'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--task", default="traverse")
    ap.add_argument("--variants", default="v1_terms,default,peak_100", help=f"comma-separated of {list(VARIANTS)}")
    ap.add_argument("--seeds", default="0", help="comma-separated seeds")
    ap.add_argument("--steps", type=int, default=2_000_000)
    ap.add_argument("--episodes", type=int, default=50, help="validation episodes per condition")
    ap.add_argument("--parallel", type=int, default=2, help="runs trained side by side")
    ap.add_argument("--out", type=Path, default=Path("runs/reward-ab"))
    args = ap.parse_args(argv)
    variants = args.variants.split(",")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        print(f"reward_ab: --variants {unknown[0]!r}: allowed {list(VARIANTS)}", file=sys.stderr)
        return 2
    seeds = [int(s) for s in args.seeds.split(",")]
    out = args.out.resolve()
    (out / "configs").mkdir(parents=True, exist_ok=True)
    for v in variants:
        (out / "configs" / f"{v}.toml").write_text(variant_config(args.task, VARIANTS[v], SCHEDULES.get(v)))
    jobs = [(v, s) for v in variants for s in seeds]
    with ThreadPoolExecutor(max_workers=args.parallel) as pool:
        folders = dict(zip(jobs, pool.map(lambda j: train(args.task, j[0], j[1], args.steps, out), jobs),
                           strict=True))
    table: dict[str, dict[str, Any]] = {}
    for name in BASELINES:
        table[name] = {"conditions": {c: row(s) for c, s in bench(args.task, name, name, args.episodes,
                                                                   out).items()}}
    for (v, s), folder in folders.items():
        timing = json.loads((folder / "timing.json").read_text())
        table[f"{v}-s{s}"] = {
            "weights": (json.dumps(VARIANTS[v]) if VARIANTS[v] else "declared") + (
                f", ramped in from {SCHEDULES[v]['initial']} to 1 by {SCHEDULES[v]['end']:,} steps" if v in SCHEDULES
                else ""), "wall_min": training_wall(timing) / 60 if training_wall(timing) else None,
            "conditions": {c: row(r) for c, r in bench(args.task, f"ppo:{folder}", f"{v}-s{s}", args.episodes,
                                                         out).items()}}
    (out / "reward_ab.json").write_text(json.dumps(table, indent=1))
    (out / "reward_ab.md").write_text(markdown(args.task, table, args.episodes, args.steps, seeds))
    print((out / "reward_ab.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
