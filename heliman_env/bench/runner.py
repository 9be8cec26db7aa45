"""Run a controller on a benchmark suite with the native vector env.

The suite's scenarios are run in batches of up to `batch_size` envs of one native vector env (all 100
at once by default). Each env plays exactly one episode: when it ends (same-step autoreset), its final
info is scored, the controller's `reset(mask)` is called for it, and whatever it does afterwards is
ignored. Padded envs of a short last batch are ignored from the start.

Each batch is self-contained (`run_batch`: its own env and its own controller, set up and reset for it),
so its episodes depend only on its seeds and settings, not on the batches before it or on the process
that runs it: a campaign (heliman_env/bench/campaign.py) runs the same batches on Ray workers and gets
the same episodes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np

from .._version import __version__
from ..controllers import ControllerError, controller_name, make_controller, setup_controller
from ..envs.registry import get_task
from ..envs.terms import NUMERICAL
from ..envs.wrappers import JoystickVectorActions
from ..errors import HeliManInputError, NonFiniteError
from ..model.params import ParameterError, integer, short_repr
from .floor import scenario_floors
from .metrics import TRACE_FIELDS, EpisodeAccumulator, summarise, worst_episode
from .suite import DEFAULT_VERSION, Suite, load_suite

DEFAULT_BATCH = 100
MAX_TRACE_BYTES = 2**30
"""Per-step traces a batch keeps for the plots (its envs x steps x TRACE_FIELDS, float64): 1 GiB. The suites'
batches of 100 envs at 0.5 s take 3 MB; a controller's own control period sets the steps."""


@dataclass
class BenchResult:
    """Episodes, summary and (optionally) the per-step traces of a bench run."""

    suite: Suite
    controller: str
    episodes: list[dict[str, Any]]
    summary: dict[str, Any]
    traces: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)  # episode index -> fields
    deck: Any = None
    aircraft: Any = None

    def worst(self) -> dict[str, Any] | None:
        return worst_episode(self.episodes)


def _merge_final_info(info: dict[str, Any], done: np.ndarray) -> dict[str, Any]:
    """The info of every env after the step: for envs that ended, their final info (the vector env has
    already reset them, and `info` holds their new episode's first state)."""
    if not done.any() or "final_info" not in info:
        return info
    final = info["final_info"]
    merged = {}
    for k, v in info.items():
        if k.startswith("_") or k in ("final_info", "final_obs"):
            continue
        if k in final:
            fv = final[k]
            mask = done.reshape(-1, *([1] * (np.ndim(v) - 1)))
            merged[k] = np.where(mask, fv, v)
        else:
            merged[k] = v
    return merged


def _act(ctrl: Any, obs: np.ndarray, info: dict[str, Any], name: str, first: bool) -> np.ndarray:
    """The controller's actions. A ValueError from its very first call is the controller not fitting the
    env (a policy of another observation space, ...) and becomes a ControllerError naming it; later ones are
    bugs and propagate."""
    if not first:
        return np.asarray(ctrl(obs, info), dtype=np.float32)
    try:
        return np.asarray(ctrl(obs, info), dtype=np.float32)
    except HeliManInputError:
        raise
    except ValueError as exc:
        raise ControllerError(f"controller {name!r} fails on its first observations of shape {obs.shape}: "
                              f"{exc}") from exc


SCORED = ("x", "y", "heading", "castor_angle", "probe_force_magnitude", "tire_side_force_ratio", "lock_side_load",
          "hangar_clearance", "time")
"""The info quantities the metrics are made of: each must be finite for every scored env."""


def _finite_rows(info: dict[str, Any]) -> np.ndarray:
    """(N,) True where every scored quantity of the env is finite."""
    ok = None
    for key in SCORED:
        a = np.isfinite(np.asarray(info[key], dtype=float))
        a = a.reshape(a.shape[0], -1).all(axis=1)
        ok = a if ok is None else ok & a
    return ok


def _nonfinite(episodes: list[dict[str, Any]], spec: Suite, episode: int, seed: int, t: float) -> NonFiniteError:
    """The error of a bench run whose plant went non-finite, carrying the episodes finished before it."""
    exc = NonFiniteError(f"bench {spec.name}: episode {episode} (seed {seed}) went non-finite at t = {t:.6g} s (the "
                         "plant's state or a scored quantity is NaN or infinite): the env's parameters are outside "
                         f"what the model can integrate; stopped, {len(episodes)} episodes finished before it are kept")
    exc.episodes = episodes
    exc.where = {"episode": episode, "seed": seed, "t": t}
    return exc


class Progress:
    """A progress bar over the env steps of a run's batches (tqdm, made at the first step, when the
    horizon is known), with the count of finished episodes."""

    def __init__(self, n_batches: int, n_total: int, desc: str) -> None:
        self.n_batches, self.n_total, self.desc = n_batches, n_total, desc
        self.done = 0
        self.bar: Any = None

    def step(self, horizon: int, ended: int) -> None:
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=self.n_batches * horizon, unit="step", desc=self.desc, leave=False)
        self.bar.update(1)
        if ended:
            self.done += ended
            self.bar.set_postfix(episodes=f"{self.done}/{self.n_total}")

    def finish_batch(self, horizon: int, steps: int) -> None:
        if self.bar is not None:
            self.bar.update(max(0, horizon - steps))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


@dataclass
class BatchResult:
    """The episodes of one batch of a bench run (a self-contained unit: its own env and controller, so any
    process or machine gives the same numbers), with what the summary needs from the run."""

    first: int  # index of the batch's first episode in the suite
    episodes: list[dict[str, Any]]
    traces: dict[int, dict[str, np.ndarray]]
    controller: str
    settings: dict[str, Any]
    action_mode: str
    env_kwargs: dict[str, Any]
    force_max: float
    wall_s: float  # from the controller's setup to the batch's last step, s
    deck: Any = None
    aircraft: Any = None


def batch_plan(n_total: int, batch_size: int) -> tuple[int, list[int]]:
    """(envs per batch, first episode index of each batch) for n_total episodes in batches of batch_size."""
    if integer(batch_size) is None or batch_size < 1:
        raise ParameterError(f"batch_size={short_repr(batch_size)}: must be a positive integer")
    n_envs = min(batch_size, n_total)
    return n_envs, list(range(0, n_total, n_envs))


def run_batch(controller: Any, spec: Suite, seeds: list[int], first: int, n_envs: int, *,
              options: dict | None = None, record_traces: bool = True, worst_trace_only: bool = False,
              env_kwargs: dict | None = None, allow_files: bool = False, bar: Any = None) -> BatchResult:
    """Play the scenarios `seeds` (episodes first .. first + len(seeds) - 1 of the suite `spec`) on a fresh
    native vector env of n_envs envs (padded with the following seeds, whose episodes are ignored) and a
    fresh controller (an instance given is set up again). With worst_trace_only, only the batch's worst
    episode keeps its trace (all a report needs: the run's worst is the worst of its batches' worst)."""
    real = len(seeds)
    if not 1 <= real <= n_envs:
        raise ValueError(f"batch of {real} seeds for {n_envs} envs")
    ctrl = make_controller(controller, options, allow_files=allow_files)
    name = controller_name(ctrl, controller)
    kw = spec.env_kwargs()
    kw["actions"] = getattr(ctrl, "actions", "full")
    kw.update(getattr(ctrl, "env_settings", None) or {})  # a trained policy's control period, action set, ...
    kw.update(env_kwargs or {})
    kw.setdefault("autoreset_mode", "same_step")  # each env's final_obs/final_info in the step that ends it
    env = gym.make_vec(spec.env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kw)
    horizon = env.unwrapped.core.max_episode_steps
    trace_bytes = (horizon + 1) * n_envs * len(TRACE_FIELDS) * 8
    if record_traces and trace_bytes > MAX_TRACE_BYTES:
        env.close()
        raise ParameterError(f"bench {spec.name}: the traces of {n_envs} envs over {horizon} steps (the "
                             f"controller's control period {kw.get('control_period')} s) would take "
                             f"{trace_bytes / 2**30:.1f} GiB, at most {MAX_TRACE_BYTES / 2**30:g}: use a smaller "
                             "--batch-size or --no-plot")
    if getattr(ctrl, "action_mode", "velocity") == "joystick":
        env = JoystickVectorActions(env)
    core = env.unwrapped.core
    force_max = float(core.deck.rsd_max_force)
    t0 = time.perf_counter()
    traces: dict[int, dict[str, np.ndarray]] = {}
    try:
        setup_controller(ctrl, env, name)
        pad = [seeds[-1] + 1 + k for k in range(n_envs - real)]
        obs, info = env.reset(seed=list(seeds) + pad)
        if hasattr(ctrl, "reset"):
            ctrl.reset(np.ones(n_envs, dtype=bool))
        acc = EpisodeAccumulator(n_envs, core.control_period, force_max, record_traces, core.max_episode_steps,
                                 core.cost_names, force_budget=spec.force_budget_fraction * force_max,
                                 cost_budget=float(core.task.cost_budget))
        plant = core.plant
        starts = np.column_stack([plant.q[:, 0], plant.q[:, 1]])
        acc.set_floors(scenario_floors(plant, core.task, core.goal[:, 0], starts, np.arange(n_envs),
                                       float(core.deck.rsd_max_speed[0]), float(core.deck.rsd_max_acceleration[0])))
        acc.start(info)
        live = np.zeros(n_envs, dtype=bool)
        live[:real] = True
        acc.finished[real:] = True
        steps = 0
        while live.any():
            actions = _act(ctrl, obs, info, name, first=steps == 0)  # a fresh controller each batch
            obs, rewards, terminated, truncated, info = env.step(actions)
            steps += 1
            done = terminated | truncated
            step_info = _merge_final_info(info, done)
            # An env whose plant went non-finite ends with failure "numerical" (the readout's `finite`
            # column) and is reset in the same step, so its info is the final info: never score it.
            broken = live & ((np.asarray(step_info["failure"]) == NUMERICAL) | ~_finite_rows(step_info))
            if broken.any():
                i = int(np.flatnonzero(broken)[0])
                finished = acc.episodes(list(seeds) + pad, first, mask=np.arange(n_envs) < real)
                raise _nonfinite(finished, spec, first + i, (list(seeds) + pad)[i],
                                 float(np.asarray(step_info["time"])[i]))
            # the plant's force-limit flag of the step is valid for envs that were not reset
            acc.update(step_info, actions, rewards, live, np.where(done, False, plant.force_limited))
            ended = done & live
            acc.finish(ended, truncated)
            live &= ~done
            if done.any() and hasattr(ctrl, "reset"):
                ctrl.reset(done)
            if bar is not None:
                bar.step(core.max_episode_steps, int(ended.sum()))
            if steps > core.max_episode_steps + 1:
                raise RuntimeError("bench: episodes did not end within the horizon")
        if bar is not None:
            bar.finish_batch(core.max_episode_steps, steps)
        episodes = acc.episodes(list(seeds) + pad, first, mask=np.arange(n_envs) < real)
        if record_traces and acc.traces is not None:
            keep = range(real)
            if worst_trace_only:
                keep = [worst_episode(episodes)["episode"] - first]
            for i in keep:
                rows = acc.traces[:, i]
                finite = np.isfinite(rows[:, 0])
                traces[first + i] = {f: rows[finite, k].astype(float) for k, f in enumerate(TRACE_FIELDS)}
    finally:
        env.close()
    return BatchResult(first, episodes, traces, name, ctrl.describe() if hasattr(ctrl, "describe") else {},
                       getattr(ctrl, "action_mode", "velocity"), dict(kw), force_max, time.perf_counter() - t0,
                       deck=core.deck, aircraft=core.aircraft)


def assemble(spec: Suite, task: str, suite: str, batches: list[BatchResult], seed_offset: int = 0) -> BenchResult:
    """The BenchResult of a run from its batches (in any order): the episodes in suite order, the summary."""
    batches = sorted(batches, key=lambda b: b.first)
    episodes = [e for b in batches for e in b.episodes]
    traces = {k: v for b in batches for k, v in b.traces.items()}
    b0 = batches[0]
    summary = summarise(episodes, task=task, suite=suite, controller=b0.controller, force_max=b0.force_max,
                        cost_budget=float(get_task(spec.env_id).cost_budget),
                        force_budget=spec.force_budget_fraction * b0.force_max)
    summary.update({
        "suite_version": spec.version, "suite_base_seed": spec.base_seed, "seed_offset": int(seed_offset),
        "env_id": spec.env_id,
        "env_kwargs": dict(b0.env_kwargs), "heliman_version": __version__,
        "action_mode": b0.action_mode,
        "rsd_force_limit_kN": b0.force_max / 1e3, "wall_time_s": float(sum(b.wall_s for b in batches)),
        "controller_settings": b0.settings,
    })  # fmt: skip
    return BenchResult(spec, b0.controller, episodes, summary, traces, deck=b0.deck, aircraft=b0.aircraft)


def bench_suite(task: str, suite: str, version: str | Any = DEFAULT_VERSION, seed_offset: int = 0) -> Suite:
    """The suite of a run, its base seed shifted by seed_offset."""
    spec = load_suite(task, suite, version)
    if integer(seed_offset) is None or spec.base_seed + seed_offset < 0:
        raise ParameterError(f"seed_offset={short_repr(seed_offset)}: an integer (the suite's base seed "
                             f"{spec.base_seed} plus it must stay >= 0)")
    if seed_offset:
        spec = replace(spec, base_seed=spec.base_seed + int(seed_offset))
    return spec


def run_bench(controller: Any, task: str, suite: str = "calm", *, episodes: int | None = None,
              version: str = DEFAULT_VERSION, batch_size: int = DEFAULT_BATCH, options: dict | None = None,
              record_traces: bool = True, progress: bool = False, env_kwargs: dict | None = None,
              seed_offset: int = 0, allow_files: bool = False) -> BenchResult:
    """Score a controller (registered name, class or instance; with allow_files, the command line's
    path/to/file.py:Class) on the suite `task`/`suite`, batch after batch in this process.

    Returns a BenchResult with one dict per episode (metrics.EPISODE_COLUMNS) and the summary.
    `seed_offset` shifts the suite's base seed: scenarios outside the benchmark, for tuning (recorded in
    the summary; benchmark numbers use 0). Each batch has its own env and controller (`run_batch`), so a
    distributed run of the same batches (heliman_env/bench/campaign.py) gives the same episodes."""
    spec = bench_suite(task, suite, version, seed_offset)
    seeds = spec.seeds(episodes)
    n_total = len(seeds)
    n_envs, firsts = batch_plan(n_total, batch_size)
    bar = Progress(len(firsts), n_total, f"{controller if isinstance(controller, str) else 'controller'} "
                   f"{spec.name}") if progress else None
    batches: list[BatchResult] = []
    try:
        for first in firsts:
            try:
                batches.append(run_batch(controller, spec, seeds[first : first + n_envs], first, n_envs,
                                         options=options, record_traces=record_traces, env_kwargs=env_kwargs,
                                         allow_files=allow_files, bar=bar))
            except NonFiniteError as exc:  # the episodes of the batches before it are kept too
                earlier = [e for b in batches for e in b.episodes]
                raise _nonfinite(earlier + exc.episodes, spec, **exc.where) from None
    finally:
        if bar is not None:
            bar.close()
    return assemble(spec, task, suite, batches, seed_offset)
