"""The batched task core under every HeliMan environment: one Plant with N aircraft, one random stream
per env, the action mapping, disturbances, domain randomisation and the compiled task kernels.

The single `gymnasium.Env` is this core with N = 1; the native vector env is the same core with N > 1.
Every random draw of env i comes from env i's own generator, and the kernels loop over envs with scalar
arithmetic, so sub-env i of a vector env seeded with s reproduces the single env seeded with s + i.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from ..model import DEFAULT_DT, Plant, load_aircraft, load_deck
from ..model import layout as L
from ..model.params import Aircraft, Deck
from ..sim.controls import joystick_velocity
from . import kernels as K
from .geometry import free_region, obstacle_segments, outline_box

_FAILURE_NAMES = np.array(K.FAILURE_REASONS, dtype=object)
ACTION_MODES = ("velocity", "joystick")
CASTOR_POLICIES = ("agent", "free", "locked")
DISTURBANCES = ("calm", "windy", "sea_state", "mixed")


@dataclass(frozen=True)
class RewardWeights:
    """Reward terms (see docs/environments.md): potential-based progress, penalties, terminal bonus."""

    progress: float = 10.0  # times the change of the shaping potential per step
    force: float = 1.0  # probe force above 70 % of the RSD limit, 0..1 at 70..100 %
    sliding: float = 0.5  # fraction of tires sliding
    travel: float = 0.5  # claw stopped at a travel limit
    lock: float = 1.0  # tail-wheel lock side load above its limit
    clearance: float = 0.5  # hangar/deck clearance under the cost threshold
    effort: float = 0.01  # 0.5 |a_rsd|^2
    time: float = 0.0  # per step (0: a time cost makes ending the episode early by failing attractive)
    success: float = 10.0
    failure: float = 50.0  # larger than any run of per-step penalties, so failing never pays


@dataclass(frozen=True)
class TaskSpec:
    """What distinguishes the task families: reset distribution, goal, success tolerances, horizon."""

    kind: int
    name: str
    episode_time: float  # s
    start_x: tuple[float, float]
    start_y: tuple[float, float]
    start_heading_deg: tuple[float, float]
    start_castor_deg: tuple[float, float]
    start_castor_mode: int  # 0 free, 1 locked at lock angle 0
    goal: str  # "straight" (heading 0, probe on the track, x where it is) or "stow" (the deck's stow pose)
    tol_heading_deg: float = 1.0
    tol_lateral: float = 0.05  # probe from the track (straighten), m
    tol_castor_deg: float = 5.0
    tol_side_force: float = 0.1  # |F_y| / mu F_z
    tol_position: float = 0.15  # stow, m
    tol_speed: float = 0.02  # m/s
    tol_yaw_rate: float = 0.01  # rad/s
    hold_time: float = 2.0  # s the success condition must hold


@dataclass(frozen=True)
class Randomisation:
    """Domain-randomisation ranges (uniform, per episode); None leaves the nominal value."""

    mass_scale: tuple[float, float] | None = None
    cg_offset_x: tuple[float, float] | None = None  # m, c.m. forward of nominal
    cg_offset_y: tuple[float, float] | None = None
    friction: tuple[float, float] | None = None  # deck mu
    rolling_resistance: tuple[float, float] | None = None


def _check_range(name: str, value: Any) -> tuple[float, float] | None:
    if value is None:
        return None
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"randomisation {name}={value!r}: expected a (low, high) pair of numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"randomisation {name}=({lo}, {hi}): need finite low <= high")
    return (lo, hi)


class TaskCore:
    """N envs of one task on one batched plant (see module docstring)."""

    def __init__(self, spec: TaskSpec, num_envs: int = 1, *, control_period: float = 0.1,
                 physics_dt: float = DEFAULT_DT, aircraft: str | Path | Aircraft = "sh60b",
                 deck: str | Path | Deck = "frigate", disturbance: str = "calm",
                 randomisation: Randomisation | dict | None = None, castor_policy: str = "agent",
                 action_mode: str = "velocity", reward_weights: RewardWeights | dict | None = None,
                 max_episode_steps: int | None = None, parallel: bool = False) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode={action_mode!r}: allowed {list(ACTION_MODES)}")
        if castor_policy not in CASTOR_POLICIES:
            raise ValueError(f"castor_policy={castor_policy!r}: allowed {list(CASTOR_POLICIES)}")
        if disturbance not in DISTURBANCES:
            raise ValueError(f"disturbance={disturbance!r}: allowed {list(DISTURBANCES)}")
        for name, v in (("control_period", control_period), ("physics_dt", physics_dt)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r}: must be a positive number of seconds")
        ratio = control_period / physics_dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"control_period={control_period} must be a whole multiple of physics_dt={physics_dt}")
        self.spec = spec
        self.num_envs = int(num_envs)
        self.control_period = float(control_period)
        self.substeps = round(ratio)
        self.aircraft = aircraft if isinstance(aircraft, Aircraft) else load_aircraft(aircraft)
        self.deck = deck if isinstance(deck, Deck) else load_deck(deck)
        self.disturbance = disturbance
        if isinstance(randomisation, dict):
            unknown = set(randomisation) - {f.name for f in fields(Randomisation)}
            if unknown:
                raise ValueError(f"randomisation key {sorted(unknown)[0]!r}: allowed "
                                 f"{[f.name for f in fields(Randomisation)]}")
            randomisation = Randomisation(**{k: _check_range(k, v) for k, v in randomisation.items()})
        self.randomisation = randomisation or Randomisation()
        if isinstance(reward_weights, dict):
            unknown = set(reward_weights) - {f.name for f in fields(RewardWeights)}
            if unknown:
                raise ValueError(f"reward_weights key {sorted(unknown)[0]!r}: allowed "
                                 f"{[f.name for f in fields(RewardWeights)]}")
            reward_weights = RewardWeights(**reward_weights)
        self.reward_weights = reward_weights or RewardWeights()
        self.castor_policy = castor_policy
        self.action_mode = action_mode
        steps = round(spec.episode_time / self.control_period)
        self.max_episode_steps = int(max_episode_steps) if max_episode_steps is not None else steps
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps!r}: must be at least 1")
        self.plant = Plant(self.aircraft, self.deck, num_envs=self.num_envs, dt=physics_dt, parallel=bool(parallel))
        self.n_tires = self.plant.num_tires
        self.n_locks = len(self.aircraft.lock_angles)
        self.obs_dim = K.OBS_BASE + self.n_tires
        self.task = np.zeros((self.num_envs, K.NK))
        self.ep = np.zeros((self.num_envs, K.NE))
        self.cfg = self._config()
        self.box = outline_box(self.aircraft)
        self.segments = obstacle_segments(self.deck)
        self.region = free_region(self.deck)
        self.buf = K.empty_arrays(self.num_envs, self.n_tires)
        self.last_actions = np.zeros((self.num_envs, 4), dtype=np.float32)
        self.rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._randomised = False

    # ------------------------------------------------------------------ configuration
    def _config(self) -> np.ndarray:
        s, w = self.spec, self.reward_weights
        cfg = np.zeros(K.NC)
        values = {
            "KIND": s.kind, "MAX_STEPS": self.max_episode_steps,
            "HOLD_STEPS": max(1, round(s.hold_time / self.control_period)),
            "TOL_PSI": math.radians(s.tol_heading_deg), "TOL_Y": s.tol_lateral,
            "TOL_CASTOR": math.radians(s.tol_castor_deg), "TOL_SIDE": s.tol_side_force, "TOL_POS": s.tol_position,
            "TOL_SPEED": s.tol_speed, "TOL_YAW_RATE": s.tol_yaw_rate, "W_PROGRESS": w.progress,
            "W_FORCE": w.force, "W_SLIDING": w.sliding, "W_TRAVEL": w.travel, "W_LOCK": w.lock,
            "W_CLEARANCE": w.clearance, "W_EFFORT": w.effort, "W_TIME": w.time, "W_SUCCESS": w.success,
            "W_FAILURE": w.failure, "FORCE_COST_FRACTION": 0.9, "CLEARANCE_COST": 0.1,
            "EPISODE_TIME": s.episode_time, "NOMINAL_STEPS": max(1, round(s.episode_time / self.control_period)),
        }  # fmt: skip
        for k, v in values.items():
            cfg[getattr(K, "C_" + k)] = v
        return cfg

    def seed(self, seed: int | None, env_ids: np.ndarray) -> None:
        """Seed env i of env_ids with seed + k (k its position), Gymnasium's np_random convention."""
        for k, i in enumerate(env_ids):
            self.rngs[i] = seeding.np_random(None if seed is None else int(seed) + k)[0]

    # ------------------------------------------------------------------ reset
    def reset_envs(self, env_ids: np.ndarray, options: dict | None = None) -> None:
        """New episodes for env_ids, drawn from each env's own generator (options may pin the start:
        x, y, heading_deg, castor_deg, castor_mode)."""
        spec = self.spec
        options = dict(options or {})
        allowed = {"x", "y", "heading_deg", "castor_deg", "castor_mode"}
        if set(options) - allowed:
            raise ValueError(f"reset option {sorted(set(options) - allowed)[0]!r}: allowed {sorted(allowed)}")
        for i in env_ids:
            rng = self.rngs[i]
            x = rng.uniform(*spec.start_x)
            y = rng.uniform(*spec.start_y)
            heading = math.radians(rng.uniform(*spec.start_heading_deg))
            castor = math.radians(rng.uniform(*spec.start_castor_deg))
            self._draw_disturbance(i, rng)
            self._draw_parameters(i, rng)
            x = float(options.get("x", x))
            y = float(options.get("y", y))
            heading = math.radians(float(options["heading_deg"])) if "heading_deg" in options else heading
            castor = math.radians(float(options["castor_deg"])) if "castor_deg" in options else castor
            mode = spec.start_castor_mode
            if self.castor_policy == "free":
                mode = 0
            elif self.castor_policy == "locked":
                mode = 1
            mode = int(options.get("castor_mode", mode))
            if mode == 1 and self.n_locks:
                castor = self.aircraft.lock_angles[0] if spec.start_castor_mode == 1 else castor
            self.plant.reset(int(i), x=x, y=y, heading=heading, castor_angle=castor, castor_mode=mode)
            if spec.goal == "stow":
                gx, gy, gpsi = self.deck.stow_pose
            else:
                gx, gy, gpsi = x, 0.0, 0.0
            self.task[i, K.K_GOAL_X] = gx
            self.task[i, K.K_GOAL_Y] = gy
            self.task[i, K.K_GOAL_PSI] = gpsi
            self.ep[i] = 0.0
            self.last_actions[i] = 0.0
        K.apply_wind(self.plant.state, self.task, self.plant.inputs)

    def _draw_disturbance(self, i: int, rng: np.random.Generator) -> None:
        t = self.task
        t[i, K.K_WIND_X : K.NK] = 0.0
        if self.disturbance == "calm":
            return
        # "mixed": calm or windy with equal probability (one draw, then the windy draws only if windy),
        # for training one policy for both conditions
        if self.disturbance == "mixed" and rng.random() < 0.5:
            return
        speed = rng.uniform(5.0, 15.0)  # m/s mean wind over the deck (10-30 kt)
        direction = rng.uniform(-math.pi, math.pi)
        t[i, K.K_WIND_X] = speed * math.cos(direction)
        t[i, K.K_WIND_Y] = speed * math.sin(direction)
        for k, period in enumerate((4.0, 11.0, 29.0)):
            t[i, K.K_GUST_A + k] = 0.15 * speed * rng.uniform(0.5, 1.0)
            t[i, K.K_GUST_W + k] = 2.0 * math.pi / (period * rng.uniform(0.8, 1.25))
            t[i, K.K_GUST_PX + k] = rng.uniform(-math.pi, math.pi)
            t[i, K.K_GUST_PY + k] = rng.uniform(-math.pi, math.pi)

    def _draw_parameters(self, i: int, rng: np.random.Generator) -> None:
        r = self.randomisation
        deck = self.deck
        if self.disturbance == "sea_state":
            # Sea state 4 class: roll up to 4 deg at 8-12 s, pitch up to 1.5 deg at 6-9 s (random phases).
            deck = deck.replace(
                deck_motion=True,
                roll_amplitude=(math.radians(rng.uniform(1.0, 4.0)),),
                roll_frequency=(2 * math.pi / rng.uniform(8.0, 12.0),),
                roll_phase=(rng.uniform(-math.pi, math.pi),),
                pitch_amplitude=(math.radians(rng.uniform(0.3, 1.5)),),
                pitch_frequency=(2 * math.pi / rng.uniform(6.0, 9.0),),
                pitch_phase=(rng.uniform(-math.pi, math.pi),),
            )
        if r.friction is not None or r.rolling_resistance is not None:
            deck = deck.replace(
                friction=rng.uniform(*r.friction) if r.friction else deck.friction,
                rolling_resistance=rng.uniform(*r.rolling_resistance) if r.rolling_resistance
                else deck.rolling_resistance,
            )
        aircraft = self.aircraft
        if r.mass_scale is not None:
            k = rng.uniform(*r.mass_scale)
            aircraft = aircraft.replace(helicopter_mass=aircraft.helicopter_mass * k,
                                        helicopter_yaw_inertia=aircraft.helicopter_yaw_inertia * k)
        if r.cg_offset_x is not None or r.cg_offset_y is not None:
            dx = rng.uniform(*r.cg_offset_x) if r.cg_offset_x else 0.0
            dy = rng.uniform(*r.cg_offset_y) if r.cg_offset_y else 0.0
            aircraft = aircraft.with_cg_offset(dx, dy)
        if aircraft is not self.aircraft or deck is not self.deck or self._randomised:
            self.plant.set_parameters(aircraft, deck, env_ids=[i])
            self._randomised = True

    def observe_reset(self, env_ids: np.ndarray) -> None:
        """Evaluate the observation of freshly reset envs (all envs are evaluated; only env_ids reset)."""
        b = self.buf
        sub = np.asarray(env_ids)
        K.evaluate(self.plant.state[sub], self.plant.params[sub], self.plant.outputs[sub], self.plant.inputs[sub],
                   self.n_tires, self.task[sub], ep := self.ep[sub], self.cfg, self.box, self.segments, self.region,
                   self.last_actions[sub], True, obs := b["obs"][sub], b["reward"][sub], b["terminated"][sub],
                   b["truncated"][sub], b["success"][sub], b["failure"][sub], b["cost_terms"][sub],
                   clr := b["clearance"][sub])
        self.ep[sub] = ep
        b["obs"][sub] = obs
        b["clearance"][sub] = clr

    # ------------------------------------------------------------------ step
    def validate_actions(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 4):
            raise ValueError(f"action of shape {np.shape(actions)}: expected ({self.num_envs}, 4) "
                             "[rsd_vx, rsd_vy, float, steer] in [-1, 1]")
        bad = ~np.isfinite(a)
        if bad.any():
            env, comp = np.argwhere(bad)[0]
            names = ("rsd_vx", "rsd_vy", "float", "steer")
            raise ValueError(f"action component {comp} ({names[comp]}) of env {env} is {a[env, comp]}: actions must "
                             "be finite numbers in [-1, 1]")
        return np.clip(a, -1.0, 1.0)

    def apply_actions(self, a: np.ndarray) -> None:
        p = self.plant
        vmax_x = p.params[:, L.P_RSD_VMAX_X]
        vmax_y = p.params[:, L.P_RSD_VMAX_Y]
        if self.action_mode == "joystick":
            vx, vy = joystick_velocity(a[:, 0], a[:, 1], vmax_x, vmax_y)  # Fig 14 profile
        else:
            vx = a[:, 0] * vmax_x
            vy = a[:, 1] * vmax_y
        p.inputs[:, L.U_RSD_VX] = vx
        p.inputs[:, L.U_RSD_VY] = vy
        p.inputs[:, L.U_FLOAT] = (a[:, 2] > 0.0).astype(float)
        if self.castor_policy == "agent" and self.n_locks:
            rising = (a[:, 3] > 0.0) & (self.ep[:, K.E_STEER_PREV] <= 0.0)
            mode = p.inputs[:, L.U_CASTOR_MODE]
            p.inputs[:, L.U_CASTOR_MODE] = np.where(rising, (mode + 1) % (self.n_locks + 1), mode)
        self.ep[:, K.E_STEER_PREV] = a[:, 3]
        self.last_actions[:] = a

    def step(self, actions: Any) -> None:
        a = self.validate_actions(actions)
        self.apply_actions(a)
        K.apply_wind(self.plant.state, self.task, self.plant.inputs)
        self.plant.step(self.substeps)
        b = self.buf
        K.evaluate(self.plant.state, self.plant.params, self.plant.outputs, self.plant.inputs, self.n_tires,
                   self.task, self.ep, self.cfg, self.box, self.segments, self.region, self.last_actions, False,
                   b["obs"], b["reward"], b["terminated"], b["truncated"], b["success"], b["failure"],
                   b["cost_terms"], b["clearance"])

    # ------------------------------------------------------------------ info
    def info_arrays(self, env_ids: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Raw SI quantities, success, failure reason and safety costs for envs (vectorised)."""
        ids = slice(None) if env_ids is None else env_ids
        p = self.plant
        b = self.buf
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
            "probe_force_magnitude": np.hypot(p.probe_force[ids, 0], p.probe_force[ids, 1]),
            "tire_side_force_ratio": p.tire_side_force_ratio[ids],
            "tire_sliding": p.tire_sliding[ids],
            "lock_side_load": p.lock_side_load[ids].copy(),
            "hangar_clearance": b["clearance"][ids].copy(),
            "is_success": b["success"][ids].copy(),
            "failure": _FAILURE_NAMES[b["failure"][ids]],
            "cost": costs.sum(axis=1),
            **{f"cost_{n}": costs[:, k].copy() for k, n in enumerate(K.COST_NAMES)},
        }

    def describe(self) -> dict[str, Any]:
        return {"task": asdict(self.spec), "reward_weights": asdict(self.reward_weights),
                "randomisation": asdict(self.randomisation), "control_period": self.control_period,
                "physics_dt": self.plant.dt, "disturbance": self.disturbance, "castor_policy": self.castor_policy,
                "action_mode": self.action_mode, "max_episode_steps": self.max_episode_steps}



