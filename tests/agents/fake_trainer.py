"""A stand-in for train.py in the sweep tests (run as `python fake_trainer.py ARGS`, like train.py): it
writes the data files of a run folder with known numbers and no training. Final success rate =
seed / 10 + 1000 x ppo.learning_rate; evaluations at 512 steps (success 0.25) and at the total (0.5 +
seed / 10, four episodes). If the file hang_seed next to the sweep folder holds k, seed k stops after
its first checkpoint and waits to be killed, unless resumed. Every call is appended to OUT/calls.txt
(the resume flag and OMP_NUM_THREADS)."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib


def main() -> int:
    p = argparse.ArgumentParser()
    for name in ("--task", "--out", "--config", "--torch-threads", "--plant-threads"):
        p.add_argument(name)
    p.add_argument("--seed", type=int)
    p.add_argument("--total-timesteps", type=int)
    p.add_argument("--resume", action="store_true")
    p.add_argument("--force", action="store_true")
    args, _ = p.parse_known_args()
    out = Path(args.out)
    if args.force and out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "calls.txt", "a") as fh:
        fh.write(f"resume={args.resume} threads={os.environ.get('OMP_NUM_THREADS')} "
                 f"torch_threads={args.torch_threads} plant_threads={args.plant_threads}\n")
    lr = 3e-4
    if args.config:
        lr = tomllib.loads(Path(args.config).read_text()).get("ppo", {}).get("learning_rate", lr)
    (out / "config.json").write_text(json.dumps({"task": args.task, "seed": args.seed, "source": args.config,
                                                 "total_timesteps": args.total_timesteps,
                                                 "ppo": {"learning_rate": lr}}))
    ckpt = out / "checkpoints" / "step_000000000512"
    ckpt.mkdir(parents=True, exist_ok=True)
    (ckpt / "manifest.json").write_text("{}")
    hang = out.parents[2] / "hang_seed"  # the sweep folder's parent (OUT is SWEEP/runs/NAME)
    if hang.is_file() and hang.read_text().strip() == str(args.seed) and not args.resume:
        (out / "pid").write_text(str(os.getpid()))
        while True:  # killed with the sweep
            time.sleep(0.2)
    (out / "eval").mkdir(exist_ok=True)
    wins = round(4 * (0.5 + args.seed / 10))
    np.savez(out / "eval" / "evaluations.npz", timesteps=np.array([512, args.total_timesteps]),
             results=np.array([[-1.0, -1.0], [1.0, 1.0]]), ep_lengths=np.ones((2, 2)),
             successes=np.array([[0.0, 0.0, 0.0, 1.0], [1.0] * wins + [0.0] * (4 - wins)]))
    (out / "evaluation").mkdir(exist_ok=True)
    (out / "evaluation" / "summary.json").write_text(json.dumps(
        {"success_rate": args.seed / 10 + 1000 * lr, "mean_return": 1.0, "peak_probe_force_kN": 5.0}))
    (out / "timing.json").write_text(json.dumps({"total_timesteps": args.total_timesteps,
                                                 "resumed_from": 512 if args.resume else 0}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
