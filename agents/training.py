"""Train an SB3 agent (PPO by default; A2C, RecurrentPPO, SAC, TD3, TQC) on a HeliMan task over the native
batched env: `heliman train` (installed with the package) and `python train.py` (a source checkout) are
this module's command.

    heliman train --task {straighten,traverse,stow} --total-timesteps N --n-envs 16 --seed 0 \
        --out runs/NAME [--algo ppo] [--config agents/configs/TASK.toml] [--resume] [--force] \
        [--tensorboard [DIR]] [--wall-budget SECONDS]

agents/algos.py builds the model from the config (agents/config.py); agents/callbacks.py holds the callbacks
(the critic warm-up, the start curriculum, the fixed-suite evaluation, the checkpoints, the task's TensorBoard
scalars and the wall budget).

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
import os
import shutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numba

from heliman_env.bench.report import write_outputs
from heliman_env.bench.runner import run_bench
from heliman_env.bench.suite import version_scoring
from heliman_env.envs.registry import get_task, task_names
from heliman_env.errors import OutputError
from heliman_env.io import ClaimedFolder, RunFolder, resolve_output_folder, write_json

from . import sweep
from .algos import (
    algorithm_class,
    build_model,
    fit_to_rollout,
    model_kwargs,
    policy_kwargs_data,
    whole_rollouts,
)
from .checkpoint import (
    NORMALIZATION_FILE,
    OPTIMIZER_FILE,
    POLICY_FILE,
    Normalization,
    PolicyFileError,
    env_record,
    read_manifest,
    restore_training,
    save_model,
)
from .config import ALGORITHMS, MAX_SEED, MAX_STEPS, MAX_THREADS, ConfigError, load_config, load_run_config
from .learning_curve import write_learning_curve
from .policy import load_policy
from .residual import AgentStructure, ResidualVectorEnv
from .runs import RunFileError, check_resumable, read_timing

if TYPE_CHECKING:
    from .callbacks import FixedSuiteEval, SaveModel

EVAL_SEED = 900_000  # fixed evaluation scenarios (EvalCallback): disjoint from training and the bench suites
TRAIN_SEED_STRIDE = 1_000  # training env seeds: seed * stride + i (i < n_envs <= 1000)


def parse_args(argv: list[str] | None = None, prog: str = "train.py") -> argparse.Namespace:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return check_args(p, p.parse_args(argv))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The training options (train.py and `heliman train`)."""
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
    if args.torch_threads is not None and not 1 <= args.torch_threads <= MAX_THREADS:
        p.error(f"--torch-threads {args.torch_threads}: allowed 1 to {MAX_THREADS}")
    if args.plant_threads is not None:
        pool = numba_threads()
        if not 1 <= args.plant_threads <= pool:
            p.error(f"--plant-threads {args.plant_threads}: allowed 1 to {pool} (numba's thread pool, "
                    "NUMBA_NUM_THREADS)")
    if not 0 < args.total_timesteps <= MAX_STEPS:
        p.error(f"--total-timesteps {args.total_timesteps}: must be positive, at most {MAX_STEPS}")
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


def main(argv: list[str] | None = None, prog: str = "train.py", trainer: Sequence[str] | None = None) -> int:
    """Train (or, with --seeds/--grid/--ray, run a sweep of training runs: agents.sweep, docs/distributed.md,
    each trial a child `python TRAINER ...`; TRAINER default `-m` this module: agents.training in a source
    checkout, heliman_gym.agents.training installed)."""
    if sweep.wants_sweep(sys.argv[1:] if argv is None else argv):
        return sweep.train_main(argv, trainer=list(trainer or ["-m", f"{__package__}.training"]),
                                parse_train_args=parse_args)
    return run(parse_args(argv, prog), argv, prog)


class RunRefused(Exception):
    """A run that cannot start or continue: the message is one line after `PROG: error: `, exit status 2."""


def run(args: argparse.Namespace, argv: list[str] | None = None, prog: str = "train.py") -> int:
    """Train from parsed options (train.py's main and `heliman train`); 2 on a user error."""
    # agents.callbacks imports stable_baselines3 and with it torch (seconds): only once a run starts, so that
    # `heliman --help` and `train.py --help` stay quick
    from .callbacks import TensorBoardError, check_tensorboard

    tensorboard_dir = None
    try:  # before anything reads the folder: a loop of links, a name too long, a file in the way
        check_run_folder(Path(args.out))
    except (RunRefused, OutputError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    try:
        # a resumed run keeps the config it was made with unless --config is given
        if args.resume and args.config is None and (Path(args.out) / "config.json").is_file():
            cfg = load_run_config(args.out, args.task, args.algo)
        else:
            cfg = load_config(args.config, args.task, args.algo)
        algorithm_class(cfg["algo"])  # sb3-contrib present if needed; hyperparameters that fit --n-envs
        cfg, notes = fit_to_rollout(cfg, args.n_envs)
        model_kwargs(cfg, args.n_envs)
        if cfg["reward_schedule"]["enabled"]:
            reward_schedule(args.task, cfg)  # its terms named by the task's reward
        if args.tensorboard is not None:  # checked before anything is written
            tensorboard_dir = check_tensorboard(args.tensorboard or str(Path(args.out) / "tensorboard"))
    except (ConfigError, TensorBoardError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    total = whole_rollouts(cfg, args.n_envs, args.total_timesteps)
    if total != args.total_timesteps:
        notes.append(f"--total-timesteps {args.total_timesteps}: SB3 collects whole rollouts, so {total} env "
                     "steps are trained")
    for note in notes:
        print(f"{prog}: note: {note}")
    out = Path(args.out)
    try:
        check_run_folder(out)
        with ClaimedFolder(out):  # two runs never write one run folder at once: held until this run ends
            return _run_claimed(args, argv, prog, cfg, out, tensorboard_dir)
    except RunRefused as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except OutputError as exc:
        print(f"{prog}: error: {exc.strerror}", file=sys.stderr)
        return 2


def check_run_folder(out: Path) -> None:
    """--out can be a run folder: not the current folder (or one holding it) nor a filesystem root, not a file,
    and no file on its way."""
    resolve_output_folder(out)  # raises OutputError
    if out.exists() and not out.is_dir():
        raise RunRefused(f"--out {str(out)!r} is a file, not a run folder")
    blocked = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
    if blocked is not None:
        raise RunRefused(f"--out {str(out)!r}: cannot create the run folder ({str(blocked)!r} is a file)")


def _run_claimed(args: argparse.Namespace, argv: list[str] | None, prog: str, cfg: dict[str, Any], out: Path,
                 tensorboard_dir: Path | None) -> int:
    """The run, once its folder is claimed: its steps in order (RunRefused: a user error, exit 2)."""
    resume_from = prepare_run_folder(args, cfg, out)
    n_plant = set_threads(args)
    envs = make_envs(args, cfg, out, resume_from is not None, n_plant, tensorboard_dir is not None)
    model = build_model(cfg, envs.train, seed=args.seed, n_envs=args.n_envs,
                        tensorboard_log=str(tensorboard_dir) if tensorboard_dir else None)
    done_steps = 0 if resume_from is None else restore(model, envs.train, resume_from, out, envs.penalty)
    save = model_saver(model, envs.train, cfg, {"task": args.task, **envs.trained_on}, envs.penalty)
    write_json(out / "config.json", run_config(args, cfg, argv))
    evaluator = make_evaluator(args, cfg, out, envs.evaluation, save)
    if resume_from is not None:
        evaluator.keep_evaluations(done_steps)
    callbacks = make_callbacks(args, cfg, out, evaluator, save, tensorboard_dir is not None, envs.penalty)
    total = whole_rollouts(cfg, args.n_envs, args.total_timesteps)  # what SB3 trains: the progress bar's end
    wall = learn(model, callbacks, total - done_steps, resumed=resume_from is not None)
    save(out, with_optimizer=False)  # the final policy, each file written to a temporary name and renamed
    timing = write_timing(args, cfg, out, model, envs.timer, evaluator, wall, done_steps, n_plant,
                          resumed=resume_from is not None)
    write_learning_curve(out)
    envs.train.close()
    envs.evaluation.close()
    print(f"trained {args.task} ({cfg['algo']}): {model.num_timesteps} env steps, {wall:.0f} s wall "
          f"({timing['steps_per_s']:.0f} steps/s; env {envs.timer.env_seconds:.0f} s, learner "
          f"{timing['learner_s']:.0f} s, evaluation {evaluator.seconds:.0f} s) -> {out}")
    if not args.no_final_eval:
        final_evaluation(args, out)
    return 0


def prepare_run_folder(args: argparse.Namespace, cfg: dict[str, Any], out: Path) -> Path | None:
    """The checkpoint to resume from (--resume), else None; a new run's folder emptied (--force) and made."""
    resume_from = None
    if args.resume:
        norm_cfg = cfg["normalize"]
        resume_from = newest_valid_checkpoint(out, norm_cfg["norm_obs"] or norm_cfg["norm_reward"])
        if resume_from is None:
            raise RunRefused(f"--resume: no valid checkpoint in {out}/{CHECKPOINTS} to resume from")
        try:  # the files the resumed run extends, now rather than once it has trained
            check_resumable(out)
        except RunFileError as exc:
            raise RunRefused(f"--resume: {exc} (train.py writes it; fix or remove it)") from None
    elif out.exists() and any(out.iterdir()):
        if not args.force:
            raise RunRefused(f"run folder {str(out)!r} exists and is not empty: use --force to overwrite it, "
                             "--resume to continue it, or another --out")
        shutil.rmtree(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunRefused(f"--out {str(out)!r}: cannot create the run folder ({exc.strerror})") from None
    return resume_from


def set_threads(args: argparse.Namespace) -> int:
    """torch's and the plant's threads for this process; returns the plant's."""
    import torch  # lazy (seconds to import): the command line's help and option errors do without

    # The env step and the learner alternate in one process: two torch threads on this 2-core machine.
    torch.set_num_threads(args.torch_threads or max(1, min(2, os.cpu_count() or 1)))
    # The plant step shares the batch among numba's threads (bit for bit the serial result, env by env):
    # with the learner on two torch threads the cores serve the env step and the update in turn.
    n_plant = plant_threads(args.plant_threads)
    if n_plant > 1:
        numba.set_num_threads(n_plant)
    return n_plant


@dataclass
class TrainingEnvs:
    """The SB3 envs of a run: `train` (VecNormalize over VecMonitor over the timed native batched env),
    `evaluation` (the fixed-suite evaluation's, normalised by `train`'s statistics), the timer of the training
    env and the record of what it trains on (agents/checkpoint.env_record)."""

    train: Any
    evaluation: Any
    timer: TimedVecEnv
    trained_on: dict[str, Any]
    penalty: Any = None  # --algo ppo_lagrangian: the cost penalty and its multiplier (agents/lagrangian.py)


def make_envs(args: argparse.Namespace, cfg: dict[str, Any], out: Path, resumed: bool, n_plant: int,
              task_scalars: bool) -> TrainingEnvs:
    """The training and evaluation envs over the native batched env (heliman_env.sb3), with the config's agent
    structure (agents/residual.py) and normalization; a new training monitor file for each segment."""
    # heliman_env.sb3 and the vec env wrappers import stable_baselines3 (and torch): lazy, as in `run`
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from heliman_env.sb3 import STEP_INFO_KEYS, make_sb3_vec_env

    from .callbacks import task_info_keys

    env_kwargs = {**cfg["env"], "parallel": n_plant > 1}
    structure = AgentStructure.from_config(cfg)

    def agent_wrap(v: Any) -> Any:
        # a fresh structure per env (its memory is per env); none for a plain PPO agent
        return ResidualVectorEnv(v, AgentStructure.from_config(cfg))

    timer = TimedVecEnv()
    # SB3 names monitor files *monitor.csv; one per training segment (the first, then each resume).
    segment = len(list(out.glob("*monitor.csv"))) if resumed else 0
    monitor = str(out / ("monitor.csv" if segment == 0 else f"resume{segment}.monitor.csv"))
    # env time includes the agent structure's base controller (it runs with the env, not the learner)
    wrap = agent_wrap if structure.active else None
    info_keys = (*STEP_INFO_KEYS, *task_info_keys(get_task(args.task))) if task_scalars else STEP_INFO_KEYS
    venv = make_sb3_vec_env(args.task, args.n_envs, seed=args.seed * TRAIN_SEED_STRIDE, wrap=wrap,
                            info_keys=info_keys, **env_kwargs)
    trained_on = env_record(venv.venv.unwrapped.core)  # task version, settings, observation columns
    venv = VecMonitor(timer.wrap(venv), filename=monitor)  # the env's own rewards, before any penalty
    penalty = None
    if cfg["algo"] == "ppo_lagrangian":
        from .lagrangian import CostPenalty, LagrangeMultiplier

        lag = cfg["lagrangian"]
        budget = get_task(args.task).cost_budget if lag["cost_budget"] == "task" else float(lag["cost_budget"])
        multiplier = LagrangeMultiplier(budget=float(budget), lr=float(lag["lr"]), kp=float(lag["kp"]),
                                        kd=float(lag["kd"]))
        venv = penalty = CostPenalty(venv, multiplier, float(cfg["env"]["control_period"]))
    norm = cfg["normalize"]
    n_eval = int(cfg["eval"]["episodes"])
    eval_venv = VecMonitor(make_sb3_vec_env(args.task, n_eval, wrap=wrap, **env_kwargs))
    if penalty is not None:
        from .lagrangian import Unpenalised

        eval_venv = Unpenalised(eval_venv)  # wrapped as the training env is (SB3's normalisation sync)
    eval_env = VecNormalize(eval_venv, training=False, norm_obs=norm["norm_obs"], norm_reward=False,
                            clip_obs=norm["clip_obs"])
    env = VecNormalize(venv, norm_obs=norm["norm_obs"], norm_reward=norm["norm_reward"],
                       clip_obs=norm["clip_obs"], gamma=norm["gamma"])
    return TrainingEnvs(env, eval_env, timer, trained_on, penalty)


def restore(model: Any, env: Any, checkpoint: Path, out: Path, penalty: Any = None) -> int:
    """The model, its optimizer and the env's normalization (and a Lagrange multiplier's state) from
    `checkpoint`; returns its env steps."""
    try:
        done_steps = restore_training(model, env, checkpoint)
    except PolicyFileError as exc:  # a checkpoint that is whole but does not fit this config's model
        raise RunRefused(f"--resume: {exc}") from None
    if penalty is not None:
        from .lagrangian import load_state

        try:
            penalty.multiplier = load_state(checkpoint)
        except ValueError as exc:
            raise RunRefused(f"--resume: {exc}") from None
    print(f"resuming {out} from {checkpoint.name} ({done_steps} steps)")
    return done_steps


def model_saver(model: Any, env: Any, cfg: dict[str, Any], extra: dict[str, Any], penalty: Any = None) -> SaveModel:
    """save(folder, with_optimizer): the model as data (agents/checkpoint.py), with the training env's
    normalization and `extra` (the task and what it trains on) in its manifest, and a Lagrange multiplier's
    state beside it (agents/lagrangian.py)."""
    from stable_baselines3.common.vec_env import VecNormalize  # lazy, as in `run`

    algorithm = cfg["algo"]
    policy_data = policy_kwargs_data(cfg)

    def save(folder: Path, with_optimizer: bool) -> None:
        normalization = Normalization.of(env) if isinstance(env, VecNormalize) else None
        save_model(model, folder, algorithm=algorithm, policy_kwargs=policy_data, normalization=normalization,
                   with_optimizer=with_optimizer, extra=extra)
        if penalty is not None:
            from .lagrangian import save_state

            save_state(penalty.multiplier, folder)

    return save


def run_config(args: argparse.Namespace, cfg: dict[str, Any], argv: list[str] | None) -> dict[str, Any]:
    """config.json: the resolved config, the run's options and its command line."""
    return {**cfg, "task": args.task, "algo": cfg["algo"], "n_envs": args.n_envs, "seed": args.seed,
            "total_timesteps": args.total_timesteps, "eval_seed": EVAL_SEED,
            "train_env_seeds": [args.seed * TRAIN_SEED_STRIDE, args.seed * TRAIN_SEED_STRIDE + args.n_envs - 1],
            "command": [sys.argv[0], *(argv if argv is not None else sys.argv[1:])]}


def make_evaluator(args: argparse.Namespace, cfg: dict[str, Any], out: Path, eval_env: Any,
                   save: SaveModel) -> FixedSuiteEval:
    """The evaluation on the fixed scenarios every [eval] freq env steps, into eval/."""
    from .callbacks import FixedSuiteEval  # lazy, as in `run`

    return FixedSuiteEval(eval_env, folder=out / "eval", save=save, eval_seed=EVAL_SEED,
                          n_eval_episodes=int(cfg["eval"]["episodes"]),
                          eval_freq=max(1, cfg["eval"]["freq"] // args.n_envs), best_model_save_path=None,
                          deterministic=True, verbose=0)


def make_callbacks(args: argparse.Namespace, cfg: dict[str, Any], out: Path, evaluator: FixedSuiteEval,
                   save: SaveModel, task_scalars: bool, penalty: Any = None) -> Any:
    """The run's callbacks, in the order SB3 calls them: the reward schedule, the critic warm-up (PPO), the
    Lagrange multiplier's update (ppo_lagrangian), the start curriculum, the evaluation, the checkpoints, the
    task's TensorBoard scalars and the wall budget."""
    from stable_baselines3.common.callbacks import CallbackList  # lazy, as in `run`

    from .callbacks import CriticWarmup, Curriculum, SafeCheckpoint, TaskScalars, WallBudget

    c = cfg["curriculum"]
    return CallbackList([
        *([reward_schedule(args.task, cfg)] if cfg["reward_schedule"]["enabled"] else []),
        *([CriticWarmup(int(cfg["agent"]["critic_warmup_steps"]))] if cfg["algo"] in ("ppo", "ppo_lagrangian")
          else []),
        *([multiplier_update(penalty)] if penalty is not None else []),
        *([Curriculum(out / "curriculum.csv", start_scale=c["start_scale"], step=c["step"], window=c["window"],
                      success_rate=c["success_rate"])] if c["enabled"] else []),
        evaluator,
        SafeCheckpoint(max(1, cfg["checkpoint"]["freq"] // args.n_envs), out / CHECKPOINTS, save),
        *([TaskScalars()] if task_scalars else []),
        *([WallBudget(args.wall_budget, lambda: evaluator.seconds)] if args.wall_budget else []),
    ])  # fmt: skip


def reward_schedule(task: str, cfg: dict[str, Any]) -> Any:
    """The RewardSchedule of cfg's [reward_schedule], its terms' final weights the task's reward with the
    config's [env] reward_weights (a term the task's reward has not is a ConfigError naming it)."""
    from heliman_env.envs.registry import get_task

    from .callbacks import RewardSchedule

    s = cfg["reward_schedule"]
    declared = {t.name: t.weight for t in get_task(task).reward}
    final = {**declared, **cfg["env"].get("reward_weights", {})}
    unknown = [t for t in s["terms"] if t not in final]
    if unknown:
        raise ConfigError(f"{cfg['source']}: reward_schedule.terms: {unknown[0]!r} is no reward term of task "
                          f"{task!r}; allowed {list(declared)}")
    return RewardSchedule({t: final[t] for t in s["terms"]}, start=s["start"], end=s["end"], initial=s["initial"])


def multiplier_update(penalty: Any) -> Any:
    from .lagrangian import MultiplierUpdate  # lazy, as in `run`

    return MultiplierUpdate(penalty)


def learn(model: Any, callbacks: Any, remaining: int, resumed: bool) -> float:
    """Train `remaining` more env steps (none: nothing to do); returns the wall time, s."""
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(remaining, callback=callbacks, progress_bar=True, reset_num_timesteps=not resumed)
    return time.perf_counter() - t0


def write_timing(args: argparse.Namespace, cfg: dict[str, Any], out: Path, model: Any, timer: TimedVecEnv,
                 evaluator: FixedSuiteEval, wall: float, done_steps: int, n_plant: int,
                 resumed: bool) -> dict[str, Any]:
    """timing.json: env, learner and evaluation time apart (a resumed run's earlier segments kept in it)."""
    import torch  # lazy, as in set_threads (imported there already)

    steps = int(model.num_timesteps) - done_steps
    eval_s = evaluator.seconds
    timing = {"wall_s": wall, "env_s": timer.env_seconds, "eval_s": eval_s,
              "learner_s": max(wall - timer.env_seconds - eval_s, 0.0),
              "learner_s_note": "wall time less the training env's steps and resets and the evaluations: the "
                                "policy's rollout forward passes, the algorithm's updates, checkpoints and callbacks",
              "env_steps": steps, "steps_per_s": steps / wall if wall > 0 else 0.0,
              "env_steps_per_env_s": steps / timer.env_seconds if timer.env_seconds > 0 else 0.0,
              "total_timesteps": int(model.num_timesteps), "resumed_from": done_steps, "algo": cfg["algo"],
              "wall_budget_s": args.wall_budget, "torch_threads": torch.get_num_threads(), "plant_threads": n_plant}
    previous = out / "timing.json"
    if resumed and previous.is_file():
        timing["previous_segments"] = read_timing(previous)
    write_json(previous, timing)
    return timing


def final_evaluation(args: argparse.Namespace, out: Path) -> None:
    """The trained policy on the bench suite --eval-suite (of the newest suite version that scores the task's
    version), into evaluation/ (the files of `heliman bench`)."""
    with RunFolder(out / "evaluation", force=True) as staging:
        result = run_bench(load_policy(out), args.task, args.eval_suite, episodes=args.eval_episodes,
                           version=version_scoring(args.task), record_traces=True, progress=False)
        write_outputs(staging, result, plots=True)
    summary = result.summary
    print(f"final evaluation ({args.eval_suite}, {args.eval_episodes} episodes): success rate "
          f"{summary['success_rate']:.2f}, peak probe force {summary['peak_probe_force_kN']:.1f} kN")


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
    sys.exit(main(prog=f"python -m {__package__}.training"))
