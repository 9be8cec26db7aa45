"""Env steps per second side by side in one process (a benchmark, not a test): HeliMan's single env at the
0.1 s and 0.5 s control periods, its native vector env at N = 1 and N = 256, the bare plant at N = 256
stepping one 0.5 s control period of physics, and MuJoCo's Hopper-v5 and HalfCheetah-v5 single envs (when
the `mujoco` package is installed) as the reference a Gymnasium user knows.

Each figure is the best of `--repeats` rounds of `--steps` steps with zero (HeliMan: the claw still) or
random (MuJoCo) actions, the rounds of all contenders interleaved so that a load on the machine falls on
all of them alike; the ratios the speed issue asks for are printed under the table.

    python benchmarks/env_speed.py --steps 3000 --repeats 5 --json benchmarks/results/env_speed.json
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import heliman_env  # noqa: E402, F401
from heliman_env.io import write_json  # noqa: E402
from heliman_env.model import Plant, load_aircraft, load_deck  # noqa: E402

TASK = "HeliMan/Traverse-v2"


def single(period: float) -> Callable[[int], float]:
    env = gym.make(TASK, control_period=period)
    env.reset(seed=0)
    a = np.zeros(env.action_space.shape, dtype=np.float32)

    def run(steps: int) -> float:
        t = time.perf_counter()
        for _ in range(steps):
            _o, _r, terminated, truncated, _i = env.step(a)
            if terminated or truncated:
                env.reset()
        return steps / (time.perf_counter() - t)

    return run


def native(n: int, period: float) -> Callable[[int], float]:
    env = gym.make_vec(TASK, num_envs=n, vectorization_mode="vector_entry_point", control_period=period)
    env.reset(seed=0)
    a = np.zeros((n, 4), dtype=np.float32)

    def run(steps: int) -> float:
        t = time.perf_counter()
        for _ in range(max(1, steps // n)):
            env.step(a)
        return max(1, steps // n) * n / (time.perf_counter() - t)

    return run


def bare(n: int, period: float) -> Callable[[int], float]:
    plant = Plant(load_aircraft(), load_deck(), num_envs=n)
    plant.reset()
    plant.set_rsd_velocity(0.1, 0.0)
    substeps = round(period / plant.dt)

    def run(steps: int) -> float:
        t = time.perf_counter()
        rounds = max(1, steps // n)
        for _ in range(rounds):
            plant.step(substeps)
        return rounds * n / (time.perf_counter() - t)

    return run


def mujoco(env_id: str) -> Callable[[int], float] | None:
    try:
        env = gym.make(env_id)
    except Exception:  # the mujoco package is optional here
        return None
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(1000)]

    def run(steps: int) -> float:
        t = time.perf_counter()
        for k in range(steps):
            _o, _r, terminated, truncated, _i = env.step(actions[k % 1000])
            if terminated or truncated:
                env.reset()
        return steps / (time.perf_counter() - t)

    return run


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    contenders: dict[str, Callable[[int], float] | None] = {
        "HeliMan single env, 0.1 s": single(0.1), "HeliMan single env, 0.5 s": single(0.5),
        "HeliMan native N=1, 0.1 s": native(1, 0.1), "HeliMan native N=256, 0.5 s": native(256, 0.5),
        "bare plant N=256, 0.5 s of RK4": bare(256, 0.5),
        "MuJoCo Hopper-v5, single env": mujoco("Hopper-v5"),
        "MuJoCo HalfCheetah-v5, single env": mujoco("HalfCheetah-v5"),
    }  # fmt: skip
    live = {k: f for k, f in contenders.items() if f is not None}
    for f in live.values():
        f(200)  # warm-up: compile, allocate
    best = dict.fromkeys(live, 0.0)
    for _ in range(args.repeats):
        for name, f in live.items():
            best[name] = max(best[name], f(args.steps))
    print("| env | env steps/s |\n|---|---|")
    for name, rate in best.items():
        print(f"| {name} | {rate:,.0f} |")
    ratios = {"single 0.1 s / Hopper-v5": ("HeliMan single env, 0.1 s", "MuJoCo Hopper-v5, single env"),
              "single 0.1 s / native N=1": ("HeliMan single env, 0.1 s", "HeliMan native N=1, 0.1 s"),
              "native N=256 / bare plant (0.5 s)": ("HeliMan native N=256, 0.5 s", "bare plant N=256, 0.5 s of RK4")}
    out = {"steps_per_s": best, "ratios": {}}
    for label, (a, b) in ratios.items():
        if a in best and b in best:
            out["ratios"][label] = best[a] / best[b]
            print(f"{label}: {best[a] / best[b]:.2f}")
    if args.json:
        write_json(args.json, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
