"""rl-zoo3 support: the shipped hyperparameter files and the hook that gives rl-zoo3 the native batched env.

    python -m rl_zoo3.train --algo ppo --env HeliMan/Traverse-v1 --gym-packages heliman_env \\
        --conf-file "$(python -m heliman_env.zoo ppo)"
    python -m rl_zoo3.enjoy --algo ppo --env HeliMan/Traverse-v1 --gym-packages heliman_env -f logs --no-render
    python -m heliman_env.zoo record_video --algo ppo --env HeliMan/Traverse-v1 -f logs -n 300

`hyperparams_file(algo)` is the path of heliman_env/data/zoo/ALGO.yml (ppo, sac, tqc; package data), one
entry per task. Each entry names `vec_env_wrapper: heliman_env.zoo.NativeVecEnv`: rl-zoo3 builds its
DummyVecEnv of n single envs (each under a Monitor), and this wrapper closes them and steps one native
vector env of the same task, settings and seeds instead (all n aircraft in one batched plant), under a
VecMonitor that writes the first env's monitor file (the other envs' Monitor files, which would stay
header-only, are removed). Everything rl-zoo3 puts on top (VecNormalize, its callbacks, evaluation,
record_video's rgb_array frames) works unchanged. rl-zoo3's record_video takes no `--gym-packages`:
`python -m heliman_env.zoo record_video ...` runs it with the tasks registered (`enjoy` too).
"""

from __future__ import annotations

import sys
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor

from .sb3 import HeliManSB3VecEnv

ZOO_ALGORITHMS = ("ppo", "sac", "tqc")


def hyperparams_file(algo: str) -> Path:
    """The shipped rl-zoo3 hyperparameter file of `algo` (heliman_env/data/zoo/ALGO.yml)."""
    if algo not in ZOO_ALGORITHMS:
        raise ValueError(f"rl-zoo3 hyperparameters for {algo!r}: shipped for {list(ZOO_ALGORITHMS)}")
    return Path(str(resources.files("heliman_env") / "data" / "zoo" / f"{algo}.yml"))


def _monitor_file(env: Any) -> str | None:
    """The file of the SB3 Monitor around a single env, if any."""
    while env is not None:
        writer = getattr(env, "results_writer", None)
        if writer is not None:
            return writer.file_handler.name
        env = getattr(env, "env", None)
    return None


def _remove_if_header_only(path: Path) -> None:
    """Remove a Monitor's file that holds no episode (its two header lines only)."""
    try:
        with open(path) as fh:
            lines = [line for _, line in zip(range(3), fh)]
    except OSError:
        return
    if len(lines) <= 2:
        path.unlink(missing_ok=True)


class NativeVecEnv(VecEnvWrapper):
    """Replaces rl-zoo3's VecEnv of n single HeliMan envs by the native vector env of the same task and
    env keyword arguments (heliman_env.sb3.HeliManSB3VecEnv): same seeds (env i seeded with seed + i at the
    first reset), one VecMonitor in place of the n Monitors."""

    def __init__(self, venv: VecEnv) -> None:
        envs = getattr(venv, "envs", None)
        if not envs:
            raise ValueError("heliman_env.zoo.NativeVecEnv wraps a DummyVecEnv of HeliMan envs (rl-zoo3's "
                             "default --vec-env dummy)")
        spec = envs[0].spec
        if spec is None or not spec.id.startswith("HeliMan/"):
            raise ValueError(f"heliman_env.zoo.NativeVecEnv: env {getattr(spec, 'id', None)!r} is not a HeliMan task")
        # the native env renders rgb_array frames (rl-zoo3's record_video asks for them); "human" it has not
        kwargs = {k: v for k, v in (spec.kwargs or {}).items() if k != "render_mode" or v == "rgb_array"}
        if spec.max_episode_steps is not None:  # gym.make's TimeLimit: the native env truncates itself
            kwargs["max_episode_steps"] = int(spec.max_episode_steps)
        monitor = _monitor_file(envs[0])
        others = [f for f in (_monitor_file(e) for e in envs[1:]) if f is not None]
        seeds = list(getattr(venv, "_seeds", []))
        num_envs = venv.num_envs
        venv.close()
        for f in others:  # the closed Monitors' files, header only: the one VecMonitor records every env
            _remove_if_header_only(Path(f))
        native = HeliManSB3VecEnv(gym.make_vec(spec.id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                                               autoreset_mode="same_step", **kwargs))
        if seeds:
            native._seeds = seeds
        self.env_id = spec.id
        self.env_kwargs = kwargs
        super().__init__(VecMonitor(native, filename=monitor))

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        return self.venv.step_wait()


ZOO_SCRIPTS = ("enjoy", "record_video")
"""rl-zoo3's scripts that `python -m heliman_env.zoo SCRIPT ...` runs with the tasks registered."""


def run_zoo_script(script: str, args: list[str]) -> int:
    """Run rl-zoo3's `script` (enjoy, record_video) as `python -m rl_zoo3.SCRIPT ARGS` would, in this process,
    where importing heliman_env has registered the tasks: record_video takes no --gym-packages, so on its
    own it knows no HeliMan id."""
    import runpy

    from . import envs  # noqa: F401  (registers the tasks)

    if script not in ZOO_SCRIPTS:
        raise ValueError(f"rl-zoo3 script {script!r}: allowed {list(ZOO_SCRIPTS)}")
    saved = sys.argv
    sys.argv = [f"rl_zoo3.{script}", *args]
    try:
        runpy.run_module(f"rl_zoo3.{script}", run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = saved
    return 0


def main(argv: list[str] | None = None) -> int:
    """`python -m heliman_env.zoo ALGO`: print the path of the shipped hyperparameter file;
    `python -m heliman_env.zoo {enjoy,record_video} ARGS...`: run rl-zoo3's script with the tasks registered."""
    args = sys.argv[1:] if argv is None else argv
    if args and args[0] in ZOO_SCRIPTS:
        return run_zoo_script(args[0], args[1:])
    if len(args) != 1 or args[0] not in ZOO_ALGORITHMS:
        print(f"usage: python -m heliman_env.zoo {{{','.join(ZOO_ALGORITHMS)}}}\n"
              f"       python -m heliman_env.zoo {{{','.join(ZOO_SCRIPTS)}}} ARGS...", file=sys.stderr)
        return 2
    print(hyperparams_file(args[0]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
