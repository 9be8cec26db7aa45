"""Per-episode metrics of a batch of envs, accumulated step by step from the vector env's info dict, and
the suite summary. Every quantity is sampled at the control period (the end of each env step), except
the peak probe force, the largest over every physics (RK4) step of the episode (`info["peak_probe_force"]`:
a control period of 0.5 s is 50 of them, and the end values alone miss a peak between them), and the RSD
force-limit flag, which the plant raises if the claw yielded at any RK4 step of the env step.

Per-episode metrics (EPISODE_COLUMNS):

- success, failure ("" for success, "timeout", or the env's failure reason), steps, time_s (episode
  time at its end), time_to_complete_s (time at success, NaN otherwise)
- peak_probe_force_kN, peak_probe_force_pct (of the RSD force limit), force_limit_steps (steps in which
  the RSD yielded at its force limit)
- peak_side_force_ratio (max over tires and time of |F_y| / mu F_z), sliding_time_s (time with any tire at
  its friction limit)
- travel_limit_hits (claw stopped at a travel limit: count of contacts, i.e. rising edges),
  lock_side_load_exceedances (rising edges of the lock side load above its limit), peak_lock_side_load_kN
- min_clearance_m (smallest signed clearance of the folded outline to the deck edges and hangar)
- control_effort (integral of vx_cmd^2 + vy_cmd^2 over the episode, normalised commands, s)
- cost (sum over steps of info["cost"], the count of constraint violations), return (sum of rewards)
- (not in episodes.csv: costs.csv) episode_cost_s, the env's `info["episode_cost"]` at the episode's end
  (seconds of constraint violation, each of the task's cost terms counted), and its terms cost_<term>_s
  (the harness's own sum of info["cost_<term>"] times the control period)
- final_heading_deg, final_y_m, final_x_m, and the start conditions start_x_m, start_y_m,
  start_heading_deg, start_castor_deg, wind_speed_mps (mean wind over the deck at the start).
- safe_success: success with the peak probe force at or under the suite's force budget (a fraction of the
  RSD limit) and the episode cost within the task's cost budget (docs/benchmarks.md, "Safe success").
- floor_kN, floor_forward_kN, floor_aft_kN: the scenario's free-castor floor (bench/floor.py), and
  excess_kN = peak_probe_force_kN - floor_kN.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

EPISODE_COLUMNS = (
    "episode", "seed", "success", "failure", "steps", "time_s", "time_to_complete_s",
    "peak_probe_force_kN", "peak_probe_force_pct", "force_limit_steps", "peak_side_force_ratio",
    "sliding_time_s", "travel_limit_hits", "lock_side_load_exceedances", "peak_lock_side_load_kN",
    "min_clearance_m", "control_effort", "cost", "return", "final_heading_deg", "final_y_m", "final_x_m",
    "start_x_m", "start_y_m", "start_heading_deg", "start_castor_deg", "wind_speed_mps",
    "safe_success", "floor_kN", "floor_forward_kN", "floor_aft_kN", "excess_kN",
)  # fmt: skip



def cost_columns(cost_names: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Columns of costs.csv, the safe-control view of each episode, for a task's cost terms."""
    return ("episode", "seed", "episode_cost_s", "over_budget", *(f"cost_{t}_s" for t in cost_names))


def cost_names_of(episodes: list[dict[str, Any]]) -> list[str]:
    """The cost terms the episode dicts carry (their cost_<term>_s keys, in order)."""
    if not episodes:
        return []
    return [k[5:-2] for k in episodes[0] if k.startswith("cost_") and k.endswith("_s")]


TRACE_FIELDS = (
    "t", "x", "y", "heading", "castor", "claw_x", "claw_y", "probe_force", "probe_fy_h", "side_force_ratio",
    "cmd_vx", "cmd_vy", "float", "locked", "clearance",
)  # fmt: skip


class EpisodeAccumulator:
    """Running metrics of N envs' current episodes (one per env), updated from info dicts.

    `start(info)` after the reset, `update(info, actions, rewards, live, force_limited)` after every
    step (info of envs that finished in that step must be their final info), `finish(mask, truncated)`
    when envs end; `episodes()` gives one dict per finished env."""

    def __init__(self, num_envs: int, control_period: float, force_max: float, record_traces: bool = False,
                 max_steps: int = 0, cost_names: tuple[str, ...] = (), force_budget: float | None = None,
                 cost_budget: float | None = None) -> None:
        self.n = int(num_envs)
        self.force_budget = force_max if force_budget is None else float(force_budget)  # N
        self.cost_budget = math.inf if cost_budget is None else float(cost_budget)  # s
        self.floors = np.zeros((int(num_envs), 2))  # N, forward and aft (set_floors)
        self.cost_names = tuple(cost_names)  # the task's cost terms (info["cost_<name>"])
        self.dt = float(control_period)
        self.force_max = float(force_max)
        n = self.n
        self.steps = np.zeros(n, dtype=int)
        self.peak_force = np.zeros(n)
        self.force_limit_steps = np.zeros(n, dtype=int)
        self.peak_side = np.zeros(n)
        self.sliding_time = np.zeros(n)
        self.travel_hits = np.zeros(n, dtype=int)
        self.lock_exceed = np.zeros(n, dtype=int)
        self.peak_lock = np.zeros(n)
        self.min_clearance = np.full(n, np.inf)
        self.effort = np.zeros(n)
        self.cost = np.zeros(n)
        self.cost_terms = np.zeros((n, len(self.cost_names)))  # s of violation per term
        self.episode_cost = np.full(n, np.nan)  # the env's info["episode_cost"] at the last step
        self.ret = np.zeros(n)
        self._travel_prev = np.zeros(n, dtype=bool)
        self._lock_prev = np.zeros(n, dtype=bool)
        self.finished = np.zeros(n, dtype=bool)
        self.success = np.zeros(n, dtype=bool)
        self.failure = np.full(n, "", dtype=object)
        self.time = np.zeros(n)
        self.final = {k: np.zeros(n) for k in ("heading", "y", "x")}
        self.start_conditions = {k: np.zeros(n) for k in ("x", "y", "heading", "castor", "wind")}
        self.record_traces = record_traces
        self.traces: np.ndarray | None = None
        if record_traces:
            self.traces = np.full((max(int(max_steps), 1) + 1, n, len(TRACE_FIELDS)), np.nan, dtype=np.float32)

    # ------------------------------------------------------------------ feeding
    def set_floors(self, floors: np.ndarray) -> None:
        """The scenarios' free-castor floors, N, (N, 2): forward and aft (bench/floor.py)."""
        self.floors[:] = np.asarray(floors, dtype=float).reshape(self.n, 2)

    def start(self, info: dict[str, Any]) -> None:
        sc = self.start_conditions
        sc["x"][:] = info["x"]
        sc["y"][:] = info["y"]
        sc["heading"][:] = np.degrees(info["heading"])
        sc["castor"][:] = np.degrees(np.arctan2(np.sin(info["castor_angle"]), np.cos(info["castor_angle"])))
        if "wind_speed" in info:
            sc["wind"][:] = info["wind_speed"]
        self.min_clearance[:] = np.asarray(info["hangar_clearance"], dtype=float)
        self._trace(0, info, np.zeros((self.n, 4)), np.ones(self.n, dtype=bool))

    def update(self, info: dict[str, Any], actions: np.ndarray, rewards: np.ndarray, live: np.ndarray,
               force_limited: np.ndarray | None = None) -> None:
        """Add one step for the envs in `live` (bool (N,)); info holds each env's state after the step."""
        live = np.asarray(live, dtype=bool) & ~self.finished
        if not live.any():
            return
        a = np.asarray(actions, dtype=float)
        force = np.asarray(info["peak_probe_force"], dtype=float)  # over the step's physics steps
        side = np.asarray(info["tire_side_force_ratio"], dtype=float)
        side_max = side.max(axis=1) if side.ndim == 2 else side
        sliding = np.asarray(info["tire_sliding"], dtype=bool)
        sliding_any = sliding.any(axis=1) if sliding.ndim == 2 else sliding
        travel = np.asarray(info["travel_limit_hit"], dtype=bool)
        lock = np.asarray(info["lock_overload"], dtype=bool)
        limited = force >= self.force_max * (1.0 - 1e-6)
        if force_limited is not None:
            limited = limited | np.asarray(force_limited, dtype=bool)
        self.steps += live
        self.peak_force = np.where(live, np.maximum(self.peak_force, force), self.peak_force)
        self.force_limit_steps += live & limited
        self.peak_side = np.where(live, np.maximum(self.peak_side, side_max), self.peak_side)
        self.sliding_time += self.dt * (live & sliding_any)
        self.travel_hits += live & travel & ~self._travel_prev
        self.lock_exceed += live & lock & ~self._lock_prev
        self._travel_prev = np.where(live, travel, self._travel_prev)
        self._lock_prev = np.where(live, lock, self._lock_prev)
        self.peak_lock = np.where(live, np.maximum(self.peak_lock, np.asarray(info["lock_side_load"], dtype=float)),
                                  self.peak_lock)
        self.min_clearance = np.where(live, np.minimum(self.min_clearance, info["hangar_clearance"]),
                                      self.min_clearance)
        self.effort += self.dt * live * (a[:, 0] ** 2 + a[:, 1] ** 2)
        self.cost += live * np.asarray(info["cost"], dtype=float)
        for k, term in enumerate(self.cost_names):
            if f"cost_{term}" in info:
                self.cost_terms[:, k] += self.dt * live * np.asarray(info[f"cost_{term}"], dtype=float)
        if "episode_cost" in info:
            self.episode_cost = np.where(live, np.asarray(info["episode_cost"], dtype=float), self.episode_cost)
        self.ret += live * np.asarray(rewards, dtype=float)
        self.time = np.where(live, info["time"], self.time)
        self.final["heading"] = np.where(live, np.degrees(info["heading"]), self.final["heading"])
        self.final["y"] = np.where(live, info["y"], self.final["y"])
        self.final["x"] = np.where(live, info["x"], self.final["x"])
        success = np.asarray(info["is_success"], dtype=bool)
        self.success = np.where(live, success, self.success)
        self.failure = np.where(live, np.asarray(info["failure"], dtype=object), self.failure)
        self._trace(None, info, a, live)

    def finish(self, mask: np.ndarray, truncated: np.ndarray | None = None) -> None:
        """Close the episodes of the envs in mask (their last update was their final step)."""
        mask = np.asarray(mask, dtype=bool) & ~self.finished
        if truncated is not None:
            tr = mask & np.asarray(truncated, dtype=bool) & ~self.success
            self.failure = np.where(tr & (self.failure == ""), "timeout", self.failure)
        self.finished |= mask

    def _trace(self, row: int | None, info: dict[str, Any], a: np.ndarray, live: np.ndarray) -> None:
        if self.traces is None:
            return
        if row is None:
            rows = self.steps
        else:
            rows = np.full(self.n, row)
        ok = live & (rows < self.traces.shape[0])
        if not ok.any():
            return
        idx = np.flatnonzero(ok)
        claw = np.asarray(info["rsd_position"], dtype=float)
        side = np.asarray(info["tire_side_force_ratio"], dtype=float)
        fields = np.stack([
            np.asarray(info["time"], dtype=float), info["x"], info["y"], info["heading"], info["castor_angle"],
            claw[:, 0], claw[:, 1], info["probe_force_magnitude"], np.asarray(info["probe_force_helicopter"])[:, 1],
            side.max(axis=1) if side.ndim == 2 else side, a[:, 0], a[:, 1],
            np.asarray(info["float"], dtype=float), np.asarray(info["castor_locked"], dtype=float),
            info["hangar_clearance"],
        ], axis=1)  # fmt: skip
        self.traces[rows[idx], idx] = fields[idx]

    # ------------------------------------------------------------------ results
    def episodes(self, seeds: list[int] | None = None, first_index: int = 0,
                 mask: np.ndarray | None = None) -> list[dict[str, Any]]:
        m = self.finished if mask is None else (np.asarray(mask, dtype=bool) & self.finished)
        out = []
        for i in np.flatnonzero(m):
            ok = bool(self.success[i])
            fail = "" if ok else (str(self.failure[i]) or "timeout")
            out.append({
                "episode": first_index + int(i), "seed": None if seeds is None else int(seeds[i]),
                "success": ok, "failure": fail, "steps": int(self.steps[i]), "time_s": float(self.time[i]),
                "time_to_complete_s": float(self.time[i]) if ok else math.nan,
                "peak_probe_force_kN": float(self.peak_force[i]) / 1e3,
                "peak_probe_force_pct": 100.0 * float(self.peak_force[i]) / self.force_max,
                "force_limit_steps": int(self.force_limit_steps[i]),
                "peak_side_force_ratio": float(self.peak_side[i]), "sliding_time_s": float(self.sliding_time[i]),
                "travel_limit_hits": int(self.travel_hits[i]),
                "lock_side_load_exceedances": int(self.lock_exceed[i]),
                "peak_lock_side_load_kN": float(self.peak_lock[i]) / 1e3,
                "min_clearance_m": float(self.min_clearance[i]), "control_effort": float(self.effort[i]),
                "cost": float(self.cost[i]), "return": float(self.ret[i]),
                "final_heading_deg": float(self.final["heading"][i]), "final_y_m": float(self.final["y"][i]),
                "final_x_m": float(self.final["x"][i]),
                "start_x_m": float(self.start_conditions["x"][i]), "start_y_m": float(self.start_conditions["y"][i]),
                "start_heading_deg": float(self.start_conditions["heading"][i]),
                "start_castor_deg": float(self.start_conditions["castor"][i]),
                "wind_speed_mps": float(self.start_conditions["wind"][i]),
                "episode_cost_s": (float(self.episode_cost[i]) if math.isfinite(self.episode_cost[i])
                                   else float(self.cost_terms[i].sum())),
                **{f"cost_{t}_s": float(self.cost_terms[i, k]) for k, t in enumerate(self.cost_names)},
                "floor_kN": float(self.floors[i].max()) / 1e3, "floor_forward_kN": float(self.floors[i, 0]) / 1e3,
                "floor_aft_kN": float(self.floors[i, 1]) / 1e3,
                "excess_kN": (float(self.peak_force[i]) - float(self.floors[i].max())) / 1e3,
            })  # fmt: skip
            e = out[-1]
            e["safe_success"] = bool(ok and self.peak_force[i] <= self.force_budget * (1.0 + 1e-12)
                                     and e["episode_cost_s"] <= self.cost_budget + 1e-9)
        return out


def _finite(values: list[float]) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    return a[np.isfinite(a)]


def _stat(values: np.ndarray, fn: Any) -> float | None:
    return float(fn(values)) if values.size else None


def constraint_violations(episodes: list[dict[str, Any]], budget: float | None) -> dict[str, Any]:
    """The safe-control summary of episodes: the episode cost (s of violation) against the task's budget,
    and per cost term the episodes that violated it and their violation times."""
    cost = np.asarray([e.get("episode_cost_s", math.nan) for e in episodes], dtype=float)
    cost = np.where(np.isfinite(cost), cost, 0.0)
    terms = {}
    for t in cost_names_of(episodes):
        v = np.asarray([e.get(f"cost_{t}_s", 0.0) for e in episodes], dtype=float)
        terms[t] = {"episodes": int((v > 0).sum()), "mean_s": float(v.mean()), "max_s": float(v.max())}
    out: dict[str, Any] = {"episode_cost_s": float(cost.mean()), "episode_cost_max_s": float(cost.max()),
                           "cost_budget_s": budget, "constraint_violations": terms}
    if budget is not None:
        out["episodes_over_budget"] = int((cost > budget + 1e-9).sum())
    return out


def summarise(episodes: list[dict[str, Any]], *, task: str, suite: str, controller: str,
              force_max: float, cost_budget: float | None = None, force_budget: float | None = None) -> dict[str, Any]:
    """The suite summary of a list of episode dicts (as from EpisodeAccumulator.episodes); `cost_budget`:
    the task's budget of episode cost, s; `force_budget`: safe success's, N."""
    n = len(episodes)
    if n == 0:
        raise ValueError("no episodes to summarise")
    col = {k: [e[k] for e in episodes] for k in EPISODE_COLUMNS if k in episodes[0]}
    success = np.asarray(col["success"], dtype=bool)
    times = _finite([e["time_to_complete_s"] for e in episodes if e["success"]])
    force = np.asarray(col["peak_probe_force_kN"], dtype=float)
    side = np.asarray(col["peak_side_force_ratio"], dtype=float)
    failures: dict[str, int] = {}
    for e in episodes:
        if not e["success"]:
            failures[e["failure"]] = failures.get(e["failure"], 0) + 1
    worst = worst_episode(episodes)
    return {
        "task": task, "suite": suite, "controller": controller, "episodes": n,
        "success_rate": float(success.mean()), "successes": int(success.sum()), "failures": failures,
        "safe_success_rate": float(np.mean([bool(e.get("safe_success", False)) for e in episodes])),
        "force_budget_kN": None if force_budget is None else float(force_budget) / 1e3,
        "mean_time_s": _stat(times, np.mean), "p95_time_s": _stat(times, lambda v: np.percentile(v, 95)),
        "peak_probe_force_kN": float(force.max()), "mean_peak_probe_force_kN": float(force.mean()),
        "peak_probe_force_pct": float(100.0 * force.max() * 1e3 / force_max),
        "force_limit_episodes": int(sum(e["force_limit_steps"] > 0 for e in episodes)),
        "peak_side_force_ratio": float(side.max()), "mean_peak_side_force_ratio": float(side.mean()),
        "mean_sliding_time_s": float(np.mean(col["sliding_time_s"])),
        "travel_limit_hits": int(np.sum(col["travel_limit_hits"])),
        "lock_side_load_exceedances": int(np.sum(col["lock_side_load_exceedances"])),
        "min_clearance_m": float(np.min(col["min_clearance_m"])),
        "mean_control_effort": float(np.mean(col["control_effort"])),
        "cost": float(np.mean(col["cost"])), "cost_total": float(np.sum(col["cost"])),
        "mean_return": float(np.mean(col["return"])),
        "mean_floor_kN": float(np.mean([e.get("floor_kN", 0.0) for e in episodes])),
        "mean_excess_kN": float(np.mean([e.get("excess_kN", 0.0) for e in episodes])),
        "max_excess_kN": float(np.max([e.get("excess_kN", 0.0) for e in episodes])),
        "worst_episode": None if worst is None else worst["episode"],
        **constraint_violations(episodes, cost_budget),
    }  # fmt: skip


def worst_episode(episodes: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The worst episode: failures before timeouts before successes, then the largest cumulative cost,
    then the largest peak probe force, then the longest time."""
    if not episodes:
        return None

    def key(e: dict[str, Any]) -> tuple:
        rank = 0 if e["success"] else (1 if e["failure"] == "timeout" else 2)
        return (rank, e["cost"], e["peak_probe_force_kN"], e["time_s"])

    return max(episodes, key=key)
