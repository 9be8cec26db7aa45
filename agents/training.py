"""Train an SB3 agent (PPO by default; A2C, RecurrentPPO, SAC, TD3, TQC) on a HeliMan task over the native
batched env: `heliman train` (installed with the package) and `python train.py` (a source checkout) are
this module's command.

    heliman train --task {straighten,traverse,stow} --total-timesteps N --n-envs 16 --seed 0 \
        --out runs/NAME [--algo ppo] [--config agents/configs/TASK.toml] [--resume] [--force] \
        [--tensorboard [DIR]] [--wall-budget SECONDS]

agents/algos.py builds the model from the config (agents/config.py), agents/callbacks.py logs the task's
scalars to TensorBoard and holds the wall budget.

The run folder receives: config.json (the resolved config and command), policy.pt, normalization.npz and
manifest.json (the policy as weights, its observation/reward normalisation as numbers, and what they are:
agents/checkpoint.py; no pickles), checkpoints/step_N/ (the same with the optimizer's state, each read back
and hashed when written; --resume continues from the newest valid one), eval/ (EvalCallback on the fixed
evaluation scenarios, and eval/best/, the policy best on them),
monitor.csv and resumeN.monitor.csv (training episodes), learning_curve.csv and .png, timing.json (env,
learner and evaluation time, apart), and evaluation/ (the same files as `heliman bench` on the task's calm
suite). An existing run folder is never overwritten without --force.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

EVAL_SEED = 900_000  # fixed evaluation scenarios (EvalCallback): disjoint from training and the bench suites
TRAIN_SEED_STRIDE = 1_000  # training env seeds: seed * stride + i (i < n_envs <= 1000)
MAX_SEED = 100  # so training seeds stay below 100,000, under the bench suites' base seeds (110,000 and up)


def parse_args(argv: list[str] | None = None, prog: str = "train.py") -> argparse.Namespace:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return check_args(p, p.parse_args(argv))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The training options (train.py and `heliman train`)."""
    from agents.config import ALGORITHMS
    from heliman_env.envs.registry import task_names

    p.add_argument("--task", required=True, choices=task_names(), help="a registered task")
    p.add_argument("--algo", default="ppo", choices=ALGORITHMS,
                   help="SB3 algorithm (default ppo; recurrent_ppo and tqc need the [contrib] extra)")
    p.add_argument("--total-timesteps", type=int, required=True, help="env steps in total (over all envs)")
    p.add_argument("--n-envs", type=int, default=32, help="envs in the native batched env (default 32)")
    p.add_argument("--seed", type=int, default=0, help="seed of the policy and the training envs")
    p.add_argument("--out", required=True, help="run folder, e.g. runs/traverse-ppo")
    p.add_argument("--config", default=None,
                   help="TOML config (default agents/configs/TASK.toml for ppo, agents/configs/ALGO/TASK.toml)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its newest checkpoint")
    p.add_argument("--force", action="store_true", help="overwrite an existing run folder")
    p.add_argument("--tensorboard", nargs="?", const="", default=None, metavar="DIR",
                   help="also log to TensorBoard, in DIR (default OUT/tensorboard; needs the [tensorboard] extra)")
    p.add_argument("--wall-budget", type=float, default=None, metavar="SECONDS",
                   help="stop training after this much wall time (evaluations not counted), even before "
                        "--total-timesteps")
    p.add_argument("--eval-suite", default="calm", help="bench suite for the final evaluation (default calm)")
    p.add_argument("--eval-episodes", type=int, default=100, help="episodes of the final evaluation")
    p.add_argument("--no-final-eval", action="store_true", help="skip the final bench evaluation")
    p.add_argument("--torch-threads", type=int, default=None,
                   help="torch threads (default 2 on 2 or more cores; 1 when two runs share 2 cores)")
    p.add_argument("--plant-threads", type=int, default=None,
                   help="threads sharing the plant step of the batched envs (default numba's thread count, "
                        "NUMBA_NUM_THREADS, at most the cores and 2; 1: the serial plant)")


def check_args(p: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.Namespace:
    """The option checks that argparse cannot make (p.error: one line, exit 2)."""
    if args.wall_budget is not None and not args.wall_budget > 0:
        p.error(f"--wall-budget {args.wall_budget}: must be a positive number of seconds")
    if args.torch_threads is not None and args.torch_threads < 1:
        p.error(f"--torch-threads {args.torch_threads}: must be at least 1")
    if args.plant_threads is not None:
        pool = numba_threads()
        if not 1 <= args.plant_threads <= pool:
            p.error(f"--plant-threads {args.plant_threads}: allowed 1 to {pool} (numba's thread pool, "
                    "NUMBA_NUM_THREADS)")
    if args.total_timesteps <= 0:
        p.error(f"--total-timesteps {args.total_timesteps}: must be positive")
    if args.n_envs < 1:
        p.error(f"--n-envs {args.n_envs}: must be at least 1")
    if not 0 <= args.seed < MAX_SEED:
        p.error(f"--seed {args.seed}: allowed 0 to {MAX_SEED - 1} (keeps training seeds disjoint from the "
                "evaluation and benchmark suites)")
    if args.n_envs > TRAIN_SEED_STRIDE:
        p.error(f"--n-envs {args.n_envs}: at most {TRAIN_SEED_STRIDE}")
    if args.resume and args.force:
        p.error("--resume and --force exclude each other")
    if args.eval_episodes < 1:
        p.error(f"--eval-episodes {args.eval_episodes}: must be at least 1")
    return args


def numba_threads() -> int:
    """The size of numba's thread pool (NUMBA_NUM_THREADS, by default the cores)."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def plant_threads(requested: int | None) -> int:
    """Threads for the plant step: as requested, else numba's pool capped at 2 (the env step and the learner
    alternate, so both cores of a 2-core machine serve each in turn; more rarely pays for 32 envs)."""
    return requested if requested is not None else max(1, min(2, numba_threads(), os.cpu_count() or 1))


CHECKPOINTS = "checkpoints"


def checkpoint_folders(out: Path) -> list[tuple[int, Path]]:
    """(timesteps, folder) of the run's checkpoints, newest first."""
    found = []
    for d in (out / CHECKPOINTS).glob("step_*"):
        try:
            found.append((int(d.name.split("_", 1)[1]), d))
        except ValueError:
            continue
    return sorted(found, reverse=True)


def newest_valid_checkpoint(out: Path, need_normalization: bool, echo: Any = print) -> Path | None:
    """The newest checkpoint whose files are all there, unchanged, readable and complete (with its
    normalization when the run normalizes); each one skipped is reported with the reason."""
    from agents.checkpoint import NORMALIZATION_FILE, OPTIMIZER_FILE, POLICY_FILE, PolicyFileError, read_manifest

    need = (POLICY_FILE, OPTIMIZER_FILE, *((NORMALIZATION_FILE,) if need_normalization else ()))
    for _steps, folder in checkpoint_folders(out):
        try:
            read_manifest(folder, need=need)
            return folder
        except PolicyFileError as exc:
            echo(f"train.py: skipping checkpoint {folder.name}: {exc}")
    return None


class TimedVecEnv:
    """Wraps a VecEnv's step_wait/reset to accumulate the wall time spent in the environment."""

    def __init__(self) -> None:
        self.env_seconds = 0.0

    def wrap(self, venv: Any) -> Any:
        step_wait, reset = venv.step_wait, venv.reset

        def timed_step_wait() -> Any:
            t = time.perf_counter()
            out = step_wait()
            self.env_seconds += time.perf_counter() - t
            return out

        def timed_reset() -> Any:
            t = time.perf_counter()
            out = reset()
            self.env_seconds += time.perf_counter() - t
            return out

        venv.step_wait, venv.reset = timed_step_wait, timed_reset
        return venv


def write_learning_curve(out: Path) -> None:
    """learning_curve.csv and .png from the evaluations and the training monitor files."""
    import csv

    import numpy as np

    from heliman_env.io import atomic_file

    rows: list[tuple[float, float, float, float, float]] = []
    train_t: list[float] = []
    train_r: list[float] = []
    offset = 0.0
    for mon in sorted(out.glob("*monitor.csv"), key=lambda p: (p.name != "monitor.csv", p.name)):
        with open(mon) as fh:
            lines = [line for line in fh if not line.startswith("#")]
        reader = csv.DictReader(lines)
        steps = offset
        for r in reader:
            steps += float(r["l"])
            train_t.append(steps)
            train_r.append(float(r["r"]))
        offset = steps
    evals = out / "eval" / "evaluations.npz"
    if evals.is_file():
        data = np.load(evals)
        succ = data["successes"].mean(axis=1) if "successes" in data and data["successes"].size else None
        for k, t in enumerate(data["timesteps"]):
            mean_train = float(np.mean([r for s, r in zip(train_t, train_r) if s <= t][-100:] or [np.nan]))
            rows.append((float(t), float(data["results"][k].mean()), float(data["results"][k].std()),
                         float(succ[k]) if succ is not None else float("nan"), mean_train))
    with atomic_file(out / "learning_curve.csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["timesteps", "eval_mean_return", "eval_std_return", "eval_success_rate", "train_mean_return_100"])
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    if train_t:
        ax[0].plot(train_t, train_r, ".", alpha=0.2, ms=2, label="training episodes")
    if rows:
        a = np.array(rows)
        ax[0].errorbar(a[:, 0], a[:, 1], yerr=a[:, 2], fmt="o-", label="evaluation (fixed suite)")
        ax[1].plot(a[:, 0], a[:, 3], "o-")
    ax[0].set(xlabel="env steps", ylabel="episode return", title="Return")
    ax[0].legend()
    ax[1].set(xlabel="env steps", ylabel="success rate", title="Evaluation success rate", ylim=(-0.05, 1.05))
    for a_ in ax:
        a_.grid(True, alpha=0.3)
    with atomic_file(out / "learning_curve.png") as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)


def critic_warmup_callback(steps: int) -> Any:
    """A callback that holds the actor (policy layers, action head, log std) fixed for the first `steps` env
    steps while the value function learns: a residual policy starts as its base controller, and policy
    gradients from an untrained critic would only push it away from it."""
    from stable_baselines3.common.callbacks import BaseCallback

    class CriticWarmup(BaseCallback):
        def _actor_parameters(self) -> list[Any]:
            pol = self.model.policy
            return [*pol.mlp_extractor.policy_net.parameters(), *pol.action_net.parameters(), pol.log_std]

        def _on_rollout_end(self) -> None:
            frozen = self.model.num_timesteps < steps
            for param in self._actor_parameters():
                param.requires_grad_(not frozen)

        def _on_step(self) -> bool:
            return True

    return CriticWarmup()


def curriculum_callback(cfg: dict[str, Any], out: Path) -> Any:
    """The training-side start curriculum ([curriculum] of the config): the training envs' start ranges
    shrunk to `start_scale` of their width about their middles, widened by `step` whenever the success rate
    of the last `window` training episodes reaches `success_rate`, up to the task's own distribution. The
    scale and the rate are logged to curriculum.csv (and a resumed run continues from the last scale).
    Evaluation and benchmark episodes always start from the task's full distribution."""
    import csv

    from stable_baselines3.common.callbacks import BaseCallback

    c = cfg["curriculum"]
    log = out / "curriculum.csv"

    class Curriculum(BaseCallback):
        def _on_training_start(self) -> None:
            self.scale = float(c["start_scale"])
            if log.is_file():
                rows = list(csv.DictReader(log.open()))
                if rows:
                    self.scale = float(rows[-1]["start_scale"])
            self.outcomes: list[bool] = []
            self._apply()

        def _apply(self) -> None:
            self.training_env.env_method("set_start_scale", self.scale)
            new = not log.is_file()
            with log.open("a", newline="") as fh:
                w = csv.writer(fh)
                if new:
                    w.writerow(["timesteps", "start_scale", "train_success_rate"])
                rate = sum(self.outcomes) / len(self.outcomes) if self.outcomes else float("nan")
                w.writerow([self.num_timesteps, self.scale, rate])

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self.outcomes.append(bool(info.get("is_success", False)))
            window = int(c["window"])
            if self.scale < 1.0 and len(self.outcomes) >= window:
                if sum(self.outcomes[-window:]) / window >= c["success_rate"]:
                    self.scale = min(1.0, self.scale + float(c["step"]))
                    self._apply()
                    self.outcomes = []
            return True

    return Curriculum()


def main(argv: list[str] | None = None, prog: str = "train.py", trainer: Sequence[str] | None = None) -> int:
    """Train (or, with --seeds/--grid/--ray, run a sweep of training runs: agents.sweep, docs/distributed.md,
    each trial a child `python TRAINER ...`; TRAINER default `-m agents.training`)."""
    from agents import sweep

    if sweep.wants_sweep(sys.argv[1:] if argv is None else argv):
        return sweep.train_main(argv, trainer=list(trainer or ["-m", "agents.training"]), parse_train_args=parse_args)
    return run(parse_args(argv, prog), argv, prog)


def run(args: argparse.Namespace, argv: list[str] | None = None, prog: str = "train.py") -> int:
    """Train from parsed options (train.py's main and `heliman train`); 2 on a user error."""
    from agents.algos import algorithm_class, model_kwargs
    from agents.callbacks import TensorBoardError, check_tensorboard
    from agents.config import ConfigError, load_config, load_run_config

    tensorboard_dir = None
    try:
        # a resumed run keeps the config it was made with unless --config is given
        if args.resume and args.config is None and (Path(args.out) / "config.json").is_file():
            cfg = load_run_config(args.out, args.task, args.algo)
        else:
            cfg = load_config(args.config, args.task, args.algo)
        algorithm_class(cfg["algo"])  # sb3-contrib present if needed; hyperparameters that fit --n-envs
        model_kwargs(cfg, args.n_envs)
        if args.tensorboard is not None:  # checked before anything is written
            tensorboard_dir = check_tensorboard(args.tensorboard or str(Path(args.out) / "tensorboard"))
    except (ConfigError, TensorBoardError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    from heliman_env.errors import OutputError
    from heliman_env.io import resolve_output_folder

    try:
        resolve_output_folder(out)  # refuses the current folder (or one holding it) and a filesystem root
    except OutputError as exc:
        print(f"{prog}: error: {exc.strerror}", file=sys.stderr)
        return 2
    if out.exists() and not out.is_dir():
        print(f"{prog}: error: --out {str(out)!r} is a file, not a run folder", file=sys.stderr)
        return 2
    blocked = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
    if blocked is not None:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the run folder ({str(blocked)!r} is a file)",
              file=sys.stderr)
        return 2
    from heliman_env.io import ClaimedFolder

    try:
        with ClaimedFolder(out):  # two runs never write one run folder at once: held until this run ends
            return _run_claimed(args, argv, prog, cfg, out, tensorboard_dir)
    except OutputError as exc:
        print(f"{prog}: error: {exc.strerror}", file=sys.stderr)
        return 2


def _run_claimed(args: argparse.Namespace, argv: list[str] | None, prog: str, cfg: dict[str, Any], out: Path,
                 tensorboard_dir: Path | None) -> int:
    """The run, once its folder is claimed."""
    from agents.algos import build_model, policy_kwargs_data

    resume_from = None
    if args.resume:
        norm_cfg = cfg["normalize"]
        resume_from = newest_valid_checkpoint(out, norm_cfg["norm_obs"] or norm_cfg["norm_reward"])
        if resume_from is None:
            print(f"{prog}: error: --resume: no valid checkpoint in {out}/{CHECKPOINTS} to resume from",
                  file=sys.stderr)
            return 2
    elif out.exists() and any(out.iterdir()):
        if not args.force:
            print(f"{prog}: error: run folder {str(out)!r} exists and is not empty: use --force to overwrite "
                  "it, --resume to continue it, or another --out", file=sys.stderr)
            return 2
        shutil.rmtree(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the run folder ({exc.strerror})", file=sys.stderr)
        return 2

    import torch

    # The env step and the learner alternate in one process: two torch threads on this 2-core machine.
    torch.set_num_threads(args.torch_threads or max(1, min(2, os.cpu_count() or 1)))
    # The plant step shares the batch among numba's threads (bit for bit the serial result, env by env):
    # with the learner on two torch threads the cores serve the env step and the update in turn.
    n_plant = plant_threads(args.plant_threads)
    if n_plant > 1:
        import numba

        numba.set_num_threads(n_plant)
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.checkpoint import Normalization, PolicyFileError, restore_training, save_model
    from agents.residual import AgentStructure, ResidualVectorEnv
    from heliman_env.io import write_csv, write_json
    from heliman_env.sb3 import make_sb3_vec_env

    env_kwargs = {**cfg["env"], "parallel": n_plant > 1}
    structure = AgentStructure.from_config(cfg)

    def agent_wrap(v: Any) -> Any:
        # a fresh structure per env (its memory is per env); none for a plain PPO agent
        return ResidualVectorEnv(v, AgentStructure.from_config(cfg))

    timer = TimedVecEnv()
    # SB3 names monitor files *monitor.csv; one per training segment (the first, then each resume).
    segment = 0 if resume_from is None else len(list(out.glob("*monitor.csv")))
    monitor = str(out / ("monitor.csv" if segment == 0 else f"resume{segment}.monitor.csv"))
    # env time includes the agent structure's base controller (it runs with the env, not the learner)
    wrap = agent_wrap if structure.active else None
    from agents.callbacks import TaskScalars, WallBudget, task_info_keys
    from heliman_env.envs.registry import get_task
    from heliman_env.sb3 import STEP_INFO_KEYS

    info_keys = (*STEP_INFO_KEYS, *task_info_keys(get_task(args.task))) if tensorboard_dir else STEP_INFO_KEYS
    venv = make_sb3_vec_env(args.task, args.n_envs, seed=args.seed * TRAIN_SEED_STRIDE, wrap=wrap,
                            info_keys=info_keys, **env_kwargs)
    from agents.checkpoint import env_record

    trained_on = env_record(venv.venv.unwrapped.core)  # task version, settings, observation columns
    venv = VecMonitor(timer.wrap(venv), filename=monitor)
    norm = cfg["normalize"]
    n_eval = int(cfg["eval"]["episodes"])
    eval_env = VecNormalize(VecMonitor(make_sb3_vec_env(args.task, n_eval, wrap=wrap, **env_kwargs)), training=False,
                            norm_obs=norm["norm_obs"], norm_reward=False, clip_obs=norm["clip_obs"])

    algorithm = cfg["algo"]
    policy_data = policy_kwargs_data(cfg)

    def save(folder: Path, with_optimizer: bool) -> None:
        """The model as data (agents/checkpoint.py), with the training env's normalization."""
        normalization = Normalization.of(env) if isinstance(env, VecNormalize) else None
        save_model(model, folder, algorithm=algorithm, policy_kwargs=policy_data, normalization=normalization,
                   with_optimizer=with_optimizer, extra={"task": args.task, **trained_on})

    class FixedSuiteEval(EvalCallback):
        """EvalCallback that replays the same evaluation scenarios each time (seeded before each), counts its
        wall time apart (its env steps and policy calls are neither training env time nor learner time) and
        keeps the policy best on them in eval/best/ as data."""

        seconds = 0.0
        saved_best = -float("inf")
        def _on_training_start(self) -> None:
            super()._on_training_start()
            self.segment_start = time.perf_counter()
            # (env steps, wall s, eval s so far), counted over the run's segments: a resumed run keeps the
            # rows up to the checkpoint it resumed from (the steps after it are trained again) and goes on
            # from the wall and evaluation time of the last of them
            self.clock: list[tuple[float, ...]] = []
            self.clock_offset = (0.0, 0.0)
            if (out / "eval" / "clock.csv").is_file():
                with open(out / "eval" / "clock.csv") as fh:
                    rows = [tuple(float(v) for v in row.split(",")) for row in fh.read().splitlines()[1:]]
                self.clock = [r for r in rows if r[0] <= self.num_timesteps]
                if self.clock:
                    self.clock_offset = (self.clock[-1][1], self.clock[-1][2])

        def _on_step(self) -> bool:
            if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
                return super()._on_step()
            self.eval_env.seed(EVAL_SEED)
            t = time.perf_counter()
            try:
                go_on = super()._on_step()
                if self.best_mean_reward > self.saved_best:
                    self.saved_best = self.best_mean_reward
                    save(out / "eval" / "best", with_optimizer=False)
                return go_on
            finally:
                self.seconds += time.perf_counter() - t
                # wall clock at each evaluation, for the time to a success rate (docs/training.md)
                wall, evals = self.clock_offset
                self.clock.append((int(self.num_timesteps), wall + time.perf_counter() - self.segment_start,
                                   evals + self.seconds))
                write_csv(out / "eval" / "clock.csv", ["timesteps", "wall_s", "eval_s"], self.clock)

    class SafeCheckpoint(BaseCallback):
        """Every `freq` calls: the model, its optimizer and normalization as data in checkpoints/step_N/,
        staged and renamed into place, each file read back and hashed (agents/checkpoint.save_model)."""

        def __init__(self, freq: int) -> None:
            super().__init__()
            self.freq = freq

        def _on_step(self) -> bool:
            if self.n_calls % self.freq == 0:
                final = out / CHECKPOINTS / f"step_{self.num_timesteps:012d}"
                staging = out / CHECKPOINTS / f".{final.name}.partial"
                shutil.rmtree(staging, ignore_errors=True)
                save(staging, with_optimizer=True)
                shutil.rmtree(final, ignore_errors=True)
                os.replace(staging, final)
            return True

    env = VecNormalize(venv, norm_obs=norm["norm_obs"], norm_reward=norm["norm_reward"],
                       clip_obs=norm["clip_obs"], gamma=norm["gamma"])
    model = build_model(cfg, env, seed=args.seed, n_envs=args.n_envs,
                        tensorboard_log=str(tensorboard_dir) if tensorboard_dir else None)
    done_steps = 0
    if resume_from is not None:
        try:
            done_steps = restore_training(model, env, resume_from)
        except PolicyFileError as exc:  # a checkpoint that is whole but does not fit this config's model
            print(f"{prog}: error: --resume: {exc}", file=sys.stderr)
            return 2
        print(f"resuming {out} from {resume_from.name} ({done_steps} steps)")
    run_config = {**cfg, "task": args.task, "algo": algorithm, "n_envs": args.n_envs, "seed": args.seed,
                  "total_timesteps": args.total_timesteps, "eval_seed": EVAL_SEED,
                  "train_env_seeds": [args.seed * TRAIN_SEED_STRIDE, args.seed * TRAIN_SEED_STRIDE + args.n_envs - 1],
                  "command": [sys.argv[0], *(argv if argv is not None else sys.argv[1:])]}
    write_json(out / "config.json", run_config)
    evaluator = FixedSuiteEval(eval_env, n_eval_episodes=n_eval, eval_freq=max(1, cfg["eval"]["freq"] // args.n_envs),
                               log_path=str(out / "eval"), best_model_save_path=None, deterministic=True, verbose=0)
    previous_evals = out / "eval" / "evaluations.npz"
    if resume_from is not None and previous_evals.is_file():
        # Keep the earlier segments' evaluations (EvalCallback rewrites the file from its own lists).
        import numpy as np

        with np.load(previous_evals) as old:
            keep = old["timesteps"] <= done_steps
            evaluator.evaluations_timesteps = [int(t) for t in old["timesteps"][keep]]
            evaluator.evaluations_results = [list(r) for r in old["results"][keep]]
            evaluator.evaluations_length = [list(r) for r in old["ep_lengths"][keep]]
            if "successes" in old:
                evaluator.evaluations_successes = [list(r) for r in old["successes"][keep]]
    callbacks = CallbackList([
        *([critic_warmup_callback(int(cfg["agent"]["critic_warmup_steps"]))] if algorithm == "ppo" else []),
        *([curriculum_callback(cfg, out)] if cfg["curriculum"]["enabled"] else []),
        evaluator,
        SafeCheckpoint(max(1, cfg["checkpoint"]["freq"] // args.n_envs)),
        *([TaskScalars()] if tensorboard_dir else []),
        *([WallBudget(args.wall_budget, lambda: evaluator.seconds)] if args.wall_budget else []),
    ])  # fmt: skip
    remaining = args.total_timesteps - done_steps
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(remaining, callback=callbacks, progress_bar=True, reset_num_timesteps=resume_from is None)
    wall = time.perf_counter() - t0
    save(out, with_optimizer=False)  # the final policy, each file written to a temporary name and renamed
    steps = int(model.num_timesteps) - done_steps
    eval_s = evaluator.seconds
    timing = {"wall_s": wall, "env_s": timer.env_seconds, "eval_s": eval_s,
              "learner_s": max(wall - timer.env_seconds - eval_s, 0.0),
              "learner_s_note": "wall time less the training env's steps and resets and the evaluations: the "
                                "policy's rollout forward passes, the algorithm's updates, checkpoints and callbacks",
              "env_steps": steps, "steps_per_s": steps / wall if wall > 0 else 0.0,
              "env_steps_per_env_s": steps / timer.env_seconds if timer.env_seconds > 0 else 0.0,
              "total_timesteps": int(model.num_timesteps), "resumed_from": done_steps, "algo": algorithm,
              "wall_budget_s": args.wall_budget, "torch_threads": torch.get_num_threads(), "plant_threads": n_plant}
    previous = out / "timing.json"
    if resume_from is not None and previous.is_file():
        timing["previous_segments"] = json.loads(previous.read_text())
    write_json(previous, timing)
    write_learning_curve(out)
    env.close()
    eval_env.close()
    print(f"trained {args.task} ({algorithm}): {model.num_timesteps} env steps, {wall:.0f} s wall "
          f"({timing['steps_per_s']:.0f} steps/s; env {timer.env_seconds:.0f} s, learner "
          f"{timing['learner_s']:.0f} s, evaluation {eval_s:.0f} s) -> {out}")
    if not args.no_final_eval:
        from agents.policy import load_policy
        from heliman_env.bench.report import write_outputs
        from heliman_env.bench.runner import run_bench
        from heliman_env.io import RunFolder

        with RunFolder(out / "evaluation", force=True) as staging:
            result = run_bench(load_policy(out), args.task, args.eval_suite, episodes=args.eval_episodes,
                               record_traces=True, progress=False)
            write_outputs(staging, result, plots=True)
        summary = result.summary
        print(f"final evaluation ({args.eval_suite}, {args.eval_episodes} episodes): success rate "
              f"{summary['success_rate']:.2f}, peak probe force {summary['peak_probe_force_kN']:.1f} kN")
    return 0


class TrainCommand:
    """`heliman train`: an entry point of the group "heliman.commands" (pyproject.toml), which the heliman
    command line discovers, so that heliman_env names no agents module."""

    name = "train"
    help = "train an SB3 agent (ppo, a2c, recurrent_ppo, sac, td3, tqc) on a task; the same as train.py"

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        add_arguments(p)
        p.set_defaults(train_parser=p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        return run(check_args(args.train_parser, args), prog="heliman train")


if __name__ == "__main__":
    sys.exit(main(prog="python -m agents.training"))
