"""rl-zoo3 against train.py: PPO training throughput with the same settings, side by side and interleaved
(a benchmark, not a test).

Three ways of training PPO on the same task with the same hyperparameters (the shipped rl-zoo3 entry,
heliman_env/data/zoo/ppo.yml, with `--n-envs` envs):

1. `train.py` (the native batched env through heliman_env.sb3, VecNormalize, VecMonitor);
2. rl-zoo3 with the shipped file as it is: `vec_env_wrapper: heliman_env.zoo.NativeVecEnv` gives it the
   native batched env;
3. rl-zoo3 with that line removed: its own DummyVecEnv of `--n-envs` single envs.

Each run trains `--steps` env steps with one torch thread, evaluations and checkpoints off; the figure is
env steps per second of `model.learn` wall time (train.py's timing.json steps_per_s; rl-zoo3's own fps,
the same quantity), so start-up is left out. The three run in turn, `--rounds` times, and the ratios
are per round, so a machine whose load changes affects each round's three alike.

    python benchmarks/zoo_throughput.py --steps 40960 --rounds 2 --json runs/zoo_throughput.json
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def _zoo_hyperparams(task_id: str, n_envs: int, native: bool) -> dict[str, Any]:
    import yaml

    data = yaml.safe_load((ROOT / "heliman_env" / "data" / "zoo" / "ppo.yml").read_text())
    h = dict(data[task_id])
    h["n_envs"] = n_envs
    if not native:
        h.pop("vec_env_wrapper")
    return h


def _train_config(h: dict[str, Any], path: Path) -> None:
    """train.py's TOML with the rl-zoo3 entry's settings (evaluations and checkpoints past the run's end)."""
    env = h["env_kwargs"]
    path.write_text(f"""[env]
disturbance = "{env['disturbance']}"
control_period = {env['control_period']}
actions = "{env['actions']}"
[ppo]
n_steps = {h['n_steps']}
batch_size = {h['batch_size']}
n_epochs = {h['n_epochs']}
gamma = {h['gamma']}
gae_lambda = {h['gae_lambda']}
clip_range = {h['clip_range']}
ent_coef = {float(h['ent_coef'])}
learning_rate = {float(h['learning_rate'])}
log_std_init = -1.0
net_arch = [128, 128]
activation = "tanh"
[normalize]
gamma = {h['gamma']}
[eval]
freq = 1000000000
episodes = 1
[checkpoint]
freq = 1000000000
""")


def run_train(task: str, h: dict[str, Any], steps: int, work: Path) -> float:
    cfg = work / "train.toml"
    _train_config(h, cfg)
    out = work / "train-run"
    subprocess.run([sys.executable, str(ROOT / "train.py"), "--task", task, "--total-timesteps", str(steps),
                    "--n-envs", str(h["n_envs"]), "--out", str(out), "--config", str(cfg), "--force",
                    "--no-final-eval", "--torch-threads", "1"], cwd=ROOT, check=True, capture_output=True)
    return float(json.loads((out / "timing.json").read_text())["steps_per_s"])


def run_zoo(task_id: str, h: dict[str, Any], steps: int, work: Path, name: str) -> float:
    import yaml

    conf = work / f"{name}.yml"
    conf.write_text(yaml.safe_dump({task_id: h}))
    logs = work / f"logs-{name}"
    done = subprocess.run([sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", task_id, "--gym-packages",
                           "heliman_env", "--conf-file", str(conf), "-n", str(steps), "--eval-freq", "-1",
                           "--log-folder", str(logs), "--seed", "0", "--num-threads", "1"],
                          cwd=ROOT, check=True, capture_output=True, text=True)
    fps = re.findall(r"\|\s+fps\s+\|\s+(\d+)", done.stdout)
    if not fps:
        raise RuntimeError(f"rl-zoo3 printed no fps:\n{done.stdout[-2000:]}")
    return float(fps[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--task", default="traverse")
    ap.add_argument("--n-envs", type=int, default=16)
    ap.add_argument("--steps", type=int, default=40960)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from heliman_env.envs.registry import get_task

    task_id = get_task(args.task).env_id
    rounds = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for r in range(args.rounds):
            row = {"train.py": run_train(args.task, _zoo_hyperparams(task_id, args.n_envs, True), args.steps, work),
                   "rl-zoo3 native": run_zoo(task_id, _zoo_hyperparams(task_id, args.n_envs, True), args.steps, work,
                                             f"native{r}"),
                   "rl-zoo3 DummyVecEnv": run_zoo(task_id, _zoo_hyperparams(task_id, args.n_envs, False), args.steps,
                                                  work, f"dummy{r}")}
            row["native / train.py"] = row["rl-zoo3 native"] / row["train.py"]
            row["DummyVecEnv / train.py"] = row["rl-zoo3 DummyVecEnv"] / row["train.py"]
            rounds.append(row)
            print(f"round {r + 1}: " + ", ".join(f"{k} {v:,.2f}" if "/" in k else f"{k} {v:,.0f} steps/s"
                                                  for k, v in row.items()), flush=True)
    result = {"task": task_id, "n_envs": args.n_envs, "steps": args.steps, "rounds": rounds}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
