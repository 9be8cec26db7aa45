"""The batched task core under every HeliMan environment: one Plant with N aircraft, one random stream per
env, the action mapping, the condition's disturbances and randomisation, and the compiled evaluation.

The single `gymnasium.Env` is this core with N = 1; the native vector env is the same core with N > 1.
Every random draw of env i comes from env i's own generator, and the kernels loop over envs with scalar
arithmetic, so sub-env i of a vector env seeded with s reproduces the single env seeded with s + i.

One step: the actions set the plant's inputs (public Plant setters), the plant advances one control period
(its readout is the measurement vector), then four compiled passes over the envs: the task quantities
(quantities.compute), the task's potential and goal (its goal kernel), the episode bookkeeping and reward
(kernels.finish_step), the observation (observation.observe).

Actions (`actions="full"`): the RSD velocity commands as fractions of the RSD's speed limits, and two
switches, float and steer (the castor lock). A switch is a position, not an edge: above +0.5 it asks for
on (float engaged, tail wheel locked), below -0.5 for off, in between it keeps the state; the state changes
only once the position has asked for the change for `switch_time` (default 1 s, at least 4 control
periods), so exploration noise does not toggle it. `actions="rsd"` is the reduced problem: the two velocity
commands only, the castor free and float off throughout.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from ..model import DEFAULT_DT, Plant, load_aircraft, load_deck
from ..model.params import Aircraft, Deck
from . import kernels as K
from . import quantities as Q
from .conditions import Condition, EpisodeDisturbance, Randomisation, get_condition, load_conditions
from .observation import ObservationSpec, observe
from .registry import Task

_FAILURE_NAMES = np.array(K.FAILURE_REASONS, dtype=object)
ACTION_SETS = {"full": ("rsd_vx", "rsd_vy", "float", "steer"), "rsd": ("rsd_vx", "rsd_vy")}
RESET_OPTIONS = ("x", "y", "heading_deg", "castor_deg", "castor_mode", "wind")
SWITCH_ON, SWITCH_OFF = 0.5, -0.5  # switch positions that ask for on / off; between them the state holds
MIN_SWITCH_STEPS = 4
# s: chosen by measurement (docs/training.md): PID and LQR succeed at 0.1-0.5 s, and PPO learns in fewer steps
# and less wall time at 0.5 s than at 0.25 s (each decision moves the aircraft far enough to be credited).
DEFAULT_CONTROL_PERIOD = 0.5


@dataclass(frozen=True)
class RewardWeights:
    """Reward terms (see docs/environments.md): potential-based progress, penalties as rates per second of
    simulated time (so the reward does not change with the control period), terminal bonus and penalty."""

    progress: float = 10.0  # times the change of the shaping potential
    force: float = 10.0  # per s, times max(0, |F_P|/F_max - 0.7) / 0.3
    sliding: float = 5.0  # per s, times the fraction of tires sliding
    travel: float = 5.0  # per s with the claw stopped at a travel limit
    lock: float = 10.0  # per s with the tail-wheel lock side load above its limit
    clearance: float = 5.0  # per s with the outline clearance under the cost threshold
    effort: float = 0.1  # per s, times 0.5 |a_rsd|^2
    time: float = 0.05  # per s: a timeout is not free, stopping short costs the time it wastes
    success: float = 50.0  # more than any run of time costs, so finishing beats stopping short
    failure: float = 50.0  # larger than any run of penalties, so failing never pays


FORCE_COST_FRACTION = 0.9
"""A step costs 1 (`cost_probe_force`) when the probe force exceeds this fraction of the RSD limit."""
CLEARANCE_COST = 0.1
"""A step costs 1 (`cost_hangar_clearance`) when the outline's clearance is under this, m."""


class TaskCore:
    """N envs of one task on one batched plant (see module docstring)."""

    def __init__(self, task: Task, num_envs: int = 1, *, control_period: float = DEFAULT_CONTROL_PERIOD,
                 physics_dt: float = DEFAULT_DT, aircraft: str | Path | Aircraft = "sh60b",
                 deck: str | Path | Deck = "frigate", disturbance: str | Condition = "calm",
                 conditions: str | Path | None = None, randomisation: Randomisation | dict | None = None,
                 actions: str = "full", switch_time: float = 1.0, reward_weights: RewardWeights | dict | None = None,
                 max_episode_steps: int | None = None, parallel: bool = False,
                 side_load_rolling: str | None = None) -> None:
        if actions not in ACTION_SETS:
            raise ValueError(f"actions={actions!r}: allowed {list(ACTION_SETS)}")
        for name, v in (("control_period", control_period), ("physics_dt", physics_dt), ("switch_time", switch_time)):
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r}: must be a positive number of seconds")
        ratio = control_period / physics_dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"control_period={control_period} must be a whole multiple of physics_dt={physics_dt}")
        self.task = task
        self.num_envs = int(num_envs)
        self.control_period = float(control_period)
        self.substeps = round(ratio)
        self.aircraft = aircraft if isinstance(aircraft, Aircraft) else load_aircraft(aircraft)
        self.deck = deck if isinstance(deck, Deck) else load_deck(deck)
        if side_load_rolling is not None:  # rolling resistance growing with side load (model/tire.py)
            self.deck = self.deck.replace(side_load_rolling=side_load_rolling)
        table = load_conditions(conditions) if conditions is not None else None
        self.condition = get_condition(disturbance, table)
        self.disturbance = self.condition.name
        if isinstance(randomisation, dict):
            randomisation = Randomisation.from_dict(randomisation)
        self.randomisation = randomisation or Randomisation()
        if isinstance(reward_weights, dict):
            unknown = set(reward_weights) - {f.name for f in fields(RewardWeights)}
            if unknown:
                raise ValueError(f"reward_weights key {sorted(unknown)[0]!r}: allowed "
                                 f"{[f.name for f in fields(RewardWeights)]}")
            reward_weights = RewardWeights(**reward_weights)
        self.reward_weights = reward_weights or RewardWeights()
        self.actions = actions
        self.action_names = ACTION_SETS[actions]
        self.action_dim = len(self.action_names)
        self.switch_time = float(switch_time)
        self.switch_steps = max(MIN_SWITCH_STEPS, round(self.switch_time / self.control_period))
        steps = round(task.episode_time / self.control_period)
        self.max_episode_steps = int(max_episode_steps) if max_episode_steps is not None else steps
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps!r}: must be at least 1")
        self.plant = Plant(self.aircraft, self.deck, num_envs=self.num_envs, dt=physics_dt, parallel=bool(parallel))
        self.n_tires = self.plant.num_tires
        self.n_locks = len(self.aircraft.lock_angles)
        self.observation = ObservationSpec(task.observation, self.plant.tire_names)
        self.obs_dim = self.observation.size
        self.goal = np.zeros((self.num_envs, Q.NG))
        self.ep = np.zeros((self.num_envs, K.NE))
        self.cfg = self._config()
        self.buf = K.empty_arrays(self.num_envs, self.obs_dim)
        self.last_actions = np.zeros((self.num_envs, self.action_dim))
        self.float_on = np.zeros(self.num_envs, dtype=bool)  # the switches' states and the steps each has
        self.locked = np.zeros(self.num_envs, dtype=bool)  # asked to change for
        self.float_count = np.zeros(self.num_envs, dtype=np.int64)
        self.lock_count = np.zeros(self.num_envs, dtype=np.int64)
        self.rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._all = np.arange(self.num_envs)
        self._randomised = False
        self.start_scale = 1.0  # < 1: start ranges shrunk about their middles (a training-side curriculum)
        self.episode_condition = np.full(self.num_envs, self.condition.name, dtype=object)  # a mixture's draw
        self._refresh_scales()

    # ------------------------------------------------------------------ configuration
    def _config(self) -> np.ndarray:
        w = self.reward_weights
        for f in fields(RewardWeights):
            v = getattr(w, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"reward_weights {f.name}={v!r}: must be a finite number")
        cfg = np.zeros(K.NC)
        cfg[K.C_MAX_STEPS] = self.max_episode_steps
        cfg[K.C_HOLD_STEPS] = max(1, round(self.task.hold_time / self.control_period))
        cfg[K.C_NOMINAL_STEPS] = max(1, round(self.task.episode_time / self.control_period))
        for name, index in (("progress", K.C_W_PROGRESS), ("success", K.C_W_SUCCESS), ("failure", K.C_W_FAILURE)):
            cfg[index] = getattr(w, name)
        for name, index in (("force", K.C_W_FORCE), ("sliding", K.C_W_SLIDING), ("travel", K.C_W_TRAVEL),
                            ("lock", K.C_W_LOCK), ("clearance", K.C_W_CLEARANCE), ("effort", K.C_W_EFFORT),
                            ("time", K.C_W_TIME)):
            cfg[index] = getattr(w, name) * self.control_period  # a rate per second, paid per step
        cfg[K.C_FORCE_COST_FRACTION] = FORCE_COST_FRACTION
        cfg[K.C_CLEARANCE_COST] = CLEARANCE_COST
        return cfg

    def _refresh_scales(self) -> None:
        """The per-env observation scales, force limits and speed limits from the plant's parameter rows."""
        self.obs_a, self.obs_b = self.observation.scale_arrays(self.plant)
        self.force_limit = self.plant.rsd_max_force.copy()
        self.speed_limit = self.plant.rsd_max_speed.copy()

    def set_start_scale(self, scale: float) -> None:
        """Shrink every start range about its middle to `scale` of its width (1: the task's distribution),
        for the envs' next resets: a curriculum for training; evaluation and benchmarks use 1."""
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not 0.0 <= scale <= 1.0:
            raise ValueError(f"start_scale={scale!r}: must be a number in [0, 1]")
        self.start_scale = float(scale)

    def _start_range(self, r: tuple[float, float]) -> tuple[float, float]:
        if self.start_scale >= 1.0:
            return r
        mid, half = 0.5 * (r[0] + r[1]), 0.5 * (r[1] - r[0]) * self.start_scale
        return mid - half, mid + half

    def seed(self, seed: int | None, env_ids: np.ndarray) -> None:
        """Seed env i of env_ids with seed + k (k its position), Gymnasium's np_random convention."""
        for k, i in enumerate(env_ids):
            self.rngs[i] = seeding.np_random(None if seed is None else int(seed) + k)[0]

    # ------------------------------------------------------------------ reset
    def reset_envs(self, env_ids: np.ndarray, options: dict | None = None) -> None:
        """New episodes for env_ids, drawn from each env's own generator (options may pin the start:
        x, y, heading_deg, castor_deg, castor_mode, and the mean wind (wx, wy), deck frame, m/s, without gusts)."""
        start = self.task.start
        options = dict(options or {})
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"reset option {sorted(unknown)[0]!r}: allowed {sorted(RESET_OPTIONS)}")
        randomised = False
        for i in env_ids:
            rng = self.rngs[i]
            x = rng.uniform(*self._start_range(start.x))
            y = rng.uniform(*self._start_range(start.y))
            heading = math.radians(rng.uniform(*self._start_range(start.heading_deg)))
            castor = math.radians(rng.uniform(*self._start_range(start.castor_deg)))
            drawn = self.condition.draw(rng, self.randomisation)
            self.episode_condition[i] = drawn.condition
            randomised |= self._apply_parameters(int(i), drawn)
            x = float(options.get("x", x))
            y = float(options.get("y", y))
            heading = math.radians(float(options["heading_deg"])) if "heading_deg" in options else heading
            castor = math.radians(float(options["castor_deg"])) if "castor_deg" in options else castor
            mode = 0 if self.actions == "rsd" else start.castor_mode  # the reduced problem: castor free
            mode = int(options.get("castor_mode", mode))
            if mode == 1 and self.n_locks:
                castor = self.aircraft.lock_angles[0] if start.castor_mode == 1 else castor
            self.plant.reset(int(i), x=x, y=y, heading=heading, castor_angle=castor, castor_mode=mode)
            wind = options.get("wind", drawn.wind)
            self.plant.set_wind(float(wind[0]), float(wind[1]), env_ids=int(i))
            if drawn.gusts is not None and "wind" not in options:
                self.plant.set_gusts(*drawn.gusts, env_ids=int(i))
            gx, gy, gpsi = self.task.goal(x, y, heading, self.deck)
            self.goal[i] = (gx, gy, gpsi, max(abs(gx - x), 1.0))
            self.ep[i] = 0.0
            self.last_actions[i] = 0.0
            self.float_on[i] = False
            self.locked[i] = mode > 0
            self.float_count[i] = 0
            self.lock_count[i] = 0
        self.plant.update_outputs(env_ids)  # the wind in the readout
        if randomised:
            self._refresh_scales()

    def _apply_parameters(self, i: int, drawn: EpisodeDisturbance) -> bool:
        """Set env i's aircraft and deck for the episode (deck motion, randomised parameters); True if the
        parameter row changed from the nominal one or was randomised before."""
        deck = self.deck
        if drawn.deck_motion is not None:
            deck = deck.replace(deck_motion=True, **drawn.deck_motion)
        p = drawn.parameters
        if "friction" in p or "rolling_resistance" in p:
            deck = deck.replace(friction=p.get("friction", deck.friction),
                                rolling_resistance=p.get("rolling_resistance", deck.rolling_resistance))
        aircraft = self.aircraft
        if "mass_scale" in p:
            k = p["mass_scale"]
            aircraft = aircraft.replace(helicopter_mass=aircraft.helicopter_mass * k,
                                        helicopter_yaw_inertia=aircraft.helicopter_yaw_inertia * k)
        if "cg_offset_x" in p or "cg_offset_y" in p:
            aircraft = aircraft.with_cg_offset(p.get("cg_offset_x", 0.0), p.get("cg_offset_y", 0.0))
        if aircraft is not self.aircraft or deck is not self.deck or self._randomised:
            self.plant.set_parameters(aircraft, deck, env_ids=[i])
            self._randomised = True
            return True
        return False

    def observe_reset(self, env_ids: np.ndarray) -> None:
        """Evaluate the observation of freshly reset envs."""
        self._evaluate(np.asarray(env_ids, dtype=np.int64), True)

    # ------------------------------------------------------------------ step
    def validate_actions(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, self.action_dim):
            raise ValueError(f"action of shape {np.shape(actions)}: expected ({self.num_envs}, {self.action_dim}) "
                             f"{list(self.action_names)} in [-1, 1]")
        bad = ~np.isfinite(a)
        if bad.any():
            env, comp = np.argwhere(bad)[0]
            raise ValueError(f"action component {comp} ({self.action_names[comp]}) of env {env} is {a[env, comp]}: "
                             "actions must be finite numbers in [-1, 1]")
        return np.clip(a, -1.0, 1.0)

    def _switch(self, position: np.ndarray, state: np.ndarray, count: np.ndarray) -> np.ndarray:
        """Advance switches (see the module docstring): the envs whose state flips this step."""
        asks = np.where(state, position < SWITCH_OFF, position > SWITCH_ON)
        count[:] = np.where(asks, count + 1, 0)
        flip = count >= self.switch_steps
        state[flip] = ~state[flip]
        count[flip] = 0
        return flip

    def apply_actions(self, a: np.ndarray) -> None:
        """RSD velocity commands (fractions of the RSD's speed limits) and, with the full action set, the
        float and steer switches (the castor locked at the aircraft's first lock angle, or free)."""
        p = self.plant
        p.set_rsd_velocity(a[:, 0] * self.speed_limit[:, 0], a[:, 1] * self.speed_limit[:, 1])
        if self.actions == "full":
            self._switch(a[:, 2], self.float_on, self.float_count)
            p.set_float(self.float_on)
            if self.n_locks and self._switch(a[:, 3], self.locked, self.lock_count).any():
                p.set_castor_mode(self.locked.astype(np.int64))
        self.last_actions[:] = a

    def step(self, actions: Any) -> None:
        self.apply_actions(self.validate_actions(actions))
        self.plant.step(self.substeps)
        self._evaluate(self._all, False)

    def _evaluate(self, ids: np.ndarray, is_reset: bool) -> None:
        b = self.buf
        quantities = b["quantities"]
        Q.compute(self.plant.readout, self.goal, ids, quantities)
        self.task.goal_kernel(quantities, ids, b["potential"], b["goal_met"])
        K.finish_step(quantities, b["potential"], b["goal_met"], self.force_limit, self.n_tires, self.ep, self.cfg,
                      self.last_actions, ids, is_reset, b["reward"], b["terminated"], b["truncated"], b["success"],
                      b["failure"], b["cost_terms"], b["reward_terms"])
        observe(quantities, self.observation.quantity_index, self.observation.transform, self.obs_a, self.obs_b,
                ids, b["obs"])

    # ------------------------------------------------------------------ info
    def info_arrays(self, env_ids: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Raw SI quantities, success, failure reason and safety costs for envs (vectorised)."""
        ids = slice(None) if env_ids is None else env_ids
        p = self.plant
        b = self.buf
        r = p.readout
        costs = b["cost_terms"][ids]
        return {
            "time": p.time[ids].copy(),
            "x": p.q[ids, 0].copy(),
            "y": p.q[ids, 1].copy(),
            "heading": p.q[ids, 2].copy(),
            "castor_angle": p.q[ids, 3].copy(),
            "castor_mode": p.castor_mode[ids],
            "castor_locked": p.castor_locked[ids],
            "float": p.float_engaged[ids],
            "rsd_position": p.claw_position[ids].copy(),
            "probe_force": p.probe_force[ids].copy(),
            "probe_force_helicopter": p.probe_force_helicopter[ids].copy(),
            "probe_force_magnitude": r[ids, Q.PROBE_FORCE].copy(),
            "tire_side_force_ratio": p.tire_side_force_ratio[ids],
            "tire_sliding": p.tire_sliding[ids],
            "lock_side_load": p.lock_side_load[ids].copy(),
            "hangar_clearance": r[ids, Q.CLEARANCE].copy(),
            "wind_speed": np.hypot(r[ids, Q.WIND_X_H], r[ids, Q.WIND_Y_H]),
            "condition": self.episode_condition[ids].copy(),
            "is_success": b["success"][ids].copy(),
            "failure": _FAILURE_NAMES[b["failure"][ids]],
            "cost": costs.sum(axis=1),
            **{f"cost_{n}": costs[:, k].copy() for k, n in enumerate(K.COST_NAMES)},
            **{f"reward_{n}": b["reward_terms"][ids, k].copy() for k, n in enumerate(K.REWARD_TERMS)},
        }

    def decode_observation(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Task quantities (SI) of all envs recovered from a batch of their observations (observation.py)."""
        return self.observation.decode(obs, self.obs_a, self.obs_b)

    def describe(self) -> dict[str, Any]:
        return {"task": self.task.env_id, "episode_time": self.task.episode_time,
                "reward_weights": asdict(self.reward_weights), "randomisation": asdict(self.randomisation),
                "control_period": self.control_period, "physics_dt": self.plant.dt,
                "disturbance": self.disturbance, "actions": self.actions, "switch_time": self.switch_time,
                "max_episode_steps": self.max_episode_steps, "observation": list(self.observation.columns)}
