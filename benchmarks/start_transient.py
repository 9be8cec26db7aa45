"""The start transient of a suite scenario: how low any controller could keep the probe force.

Every episode starts at rest with the wind and the deck's roll applied at t = 0. Over the first control
periods a controller can only choose claw velocities (a castor or float switch takes effect after being
held for its switch time, 2 s at the default 0.5 s period), so every controller's commands lie in a small
box. This script steps one native vector env with a grid of command sequences over that box from the same
scenario and reports the least peak probe force (over the physics steps) next to holding the claw still:

    python benchmarks/start_transient.py --task traverse --condition sea_state --episodes 31,70,77
    python benchmarks/start_transient.py ... --lateral 6 --stop 4   # 6 lateral commands, then 4 at rest

By default the grid is over both claw velocities for `--periods` control periods (levels^(2 periods)
sequences); with `--lateral K` only the lateral velocity varies, for K periods, after which the claw is
commanded to rest for `--stop` more periods (so the peak includes stopping the aircraft again). The grid's
least peak is an upper estimate of the true least peak (a finer grid can only lower it).
"""

from __future__ import annotations

import argparse
import itertools

import gymnasium as gym
import numpy as np

import heliman_env  # noqa: F401
from heliman_env.bench.suite import DEFAULT_VERSION, load_suite


def least_peaks(task: str, condition: str, episodes: list[int], *, levels: int = 7, periods: int = 2,
                lateral: int = 0, stop: int = 0, version: str = DEFAULT_VERSION) -> list[dict]:
    spec = load_suite(task, condition, version)
    seeds = spec.seeds()
    values = np.linspace(-1.0, 1.0, levels)
    if lateral:
        grid = np.array(list(itertools.product(values, repeat=lateral)), dtype=np.float32)
        decisions, columns = lateral, (1,)
    else:
        grid = np.array(list(itertools.product(values, repeat=2 * periods)), dtype=np.float32)
        decisions, columns = periods, (0, 1)
    n = len(grid)
    env = gym.make_vec(spec.env_id, num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode="same_step",
                       **spec.env_kwargs())
    still = int(np.argmin(np.abs(grid).sum(axis=1)))
    period = float(env.unwrapped.core.control_period)
    rows = []
    try:
        for e in episodes:
            env.reset(seed=[seeds[e]] * n)
            peak = np.zeros(n)
            for k in range(decisions + stop):
                a = np.zeros((n, 4), dtype=np.float32)
                if k < decisions:
                    a[:, list(columns)] = grid[:, k * len(columns) : (k + 1) * len(columns)]
                _obs, _r, _te, _tr, info = env.step(a)
                peak = np.maximum(peak, np.asarray(info["peak_probe_force"], dtype=float))
            best = int(np.argmin(peak))
            rows.append({"episode": e, "least_peak_kN": peak[best] / 1e3, "still_peak_kN": peak[still] / 1e3,
                         "commands": [round(float(v), 3) for v in grid[best]], "seconds": (decisions + stop) * period})
    finally:
        env.close()
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="traverse")
    ap.add_argument("--condition", default="sea_state")
    ap.add_argument("--episodes", default="31,70,77", help="suite scenario indices, comma-separated")
    ap.add_argument("--levels", type=int, default=7, help="grid levels per command, from -1 to 1 (normalised)")
    ap.add_argument("--periods", type=int, default=2, help="control periods of both commands (default grid)")
    ap.add_argument("--lateral", type=int, default=0, help="K: vary only the lateral command, K periods")
    ap.add_argument("--stop", type=int, default=0, help="periods commanded to rest after the grid's")
    ap.add_argument("--version", default=DEFAULT_VERSION)
    args = ap.parse_args(argv)
    episodes = [int(v) for v in args.episodes.split(",") if v.strip()]
    for r in least_peaks(args.task, args.condition, episodes, levels=args.levels, periods=args.periods,
                         lateral=args.lateral, stop=args.stop, version=args.version):
        print(f"{args.task}/{args.condition} scenario {r['episode']}: first {r['seconds']:.1f} s, least peak "
              f"{r['least_peak_kN']:.2f} kN (claw held still {r['still_peak_kN']:.2f} kN), commands {r['commands']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
