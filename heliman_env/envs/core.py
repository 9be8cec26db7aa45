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

import itertools
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from ..errors import ResetNeededError
from ..model import DT_RANGE, INTEGRATORS, Plant, load_aircraft, load_deck
from ..model.params import MAX_WIND_SPEED, Aircraft, Deck, ParameterError, finite_number, integer, short_repr
from ..model.params.deck import SIDE_LOAD_ROLLING
from . import kernels as K
from . import quantities as Q
from . import terms as T
from .conditions import (
    Condition,
    EpisodeDisturbance,
    Randomisation,
    get_condition,
    leaf_conditions,
    load_conditions,
)
from .disturbances import ActuationDelay, ObservationNoise, check_delay
from .info import InfoLayout, fill_info, single_info, vector_info
from .observation import ObservationSpec, observe
from .task import Task

ACTION_SETS = {"full": ("rsd_vx", "rsd_vy", "float", "steer"), "rsd": ("rsd_vx", "rsd_vy")}
RESET_OPTIONS = ("x", "y", "heading_deg", "castor_deg", "castor_mode", "wind")
SWITCH_ON, SWITCH_OFF = 0.5, -0.5  # switch positions that ask for on / off; between them the state holds
MIN_SWITCH_STEPS = 4
MAX_ANGLE_DEG = 360.0  # reset options heading_deg and castor_deg lie within +-this
# s: chosen by measurement (docs/training.md): PID and LQR succeed at 0.1-0.5 s, and PPO learns in fewer steps
# and less wall time at 0.5 s than at 0.25 s (each decision moves the aircraft far enough to be credited).
DEFAULT_CONTROL_PERIOD = 0.5
MAX_NUM_ENVS = 2**16  # envs of one core: 16 times the largest batch the speed benchmark times, about 0.6 GB


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """A seed: None or an integer >= 0 (Python or numpy; not a bool, not a float). ParameterError otherwise."""
    if seed is None:
        return None
    n = integer(seed)
    if n is None or n < 0:
        raise ParameterError(f"{name}={short_repr(seed)}: must be None or an integer >= 0 (not a float or a bool)")
    return n


def real_actions(actions: Any, expected: str) -> np.ndarray:
    """Actions as float64, refusing what is not real numbers: text (numpy would parse "1"), complex numbers
    (it would drop the imaginary part), booleans and integers beyond 64 bits (ParameterError naming what is
    `expected`)."""
    try:
        a = np.asarray(actions)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"action {short_repr(actions)}: expected {expected}") from None
    if a.dtype.kind not in "iuf":
        raise ParameterError(f"action {short_repr(actions)} ({a.dtype}): expected real {expected}")
    return a.astype(np.float64, copy=False)


def check_arguments(task: Task, num_envs: int, control_period: float, physics_dt: float | None, switch_time: float,
                    integrator: str, actions: str, max_episode_steps: int | None, parallel: bool, aircraft: object,
                    deck: object, conditions: object, disturbance: object,
                    side_load_rolling: str | None) -> tuple[float, int]:
    """TaskCore's arguments checked before anything is built (ParameterError naming the argument, its value
    and what is allowed): the physics step (the integrator's default where None) and the physics steps per
    control period."""
    if not isinstance(actions, str) or actions not in ACTION_SETS:
        raise ParameterError(f"actions={short_repr(actions)}: allowed {list(ACTION_SETS)}")
    if not isinstance(integrator, str) or integrator not in INTEGRATORS:
        raise ParameterError(f"integrator={short_repr(integrator)}: allowed {list(INTEGRATORS)}")
    if physics_dt is None:
        physics_dt = INTEGRATORS[integrator].default_dt
    for name, v in (("control_period", control_period), ("physics_dt", physics_dt), ("switch_time", switch_time)):
        if finite_number(v) is None or not v > 0:
            raise ParameterError(f"{name}={short_repr(v)}: must be a positive number of seconds")
    if not DT_RANGE[0] <= physics_dt <= DT_RANGE[1]:
        raise ParameterError(f"physics_dt={physics_dt!r}: the RK4 step must lie in [{DT_RANGE[0]}, "
                             f"{DT_RANGE[1]}] s")
    ratio = control_period / physics_dt
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ParameterError(f"control_period={control_period} must be a whole multiple of "
                             f"physics_dt={physics_dt}")
    if integer(num_envs) is None or not 1 <= num_envs <= MAX_NUM_ENVS:
        raise ParameterError(f"num_envs={short_repr(num_envs)}: must be an integer from 1 to {MAX_NUM_ENVS} "
                             "(about 9 kB of plant and task arrays each)")
    if not control_period < task.episode_time:
        raise ParameterError(f"control_period={control_period!r}: must be shorter than the {task.name} episode "
                             f"({task.episode_time:g} s): an episode is at least one control period")
    if max_episode_steps is not None and (integer(max_episode_steps) is None or max_episode_steps < 1):
        raise ParameterError(f"max_episode_steps={short_repr(max_episode_steps)}: must be None or an integer >= 1")
    if not isinstance(parallel, (bool, np.bool_)):
        raise ParameterError(f"parallel={short_repr(parallel)}: must be True or False")
    for name, v, cls in (("aircraft", aircraft, Aircraft), ("deck", deck, Deck)):
        if not isinstance(v, (str, Path, cls)):
            raise ParameterError(f"{name}={short_repr(v)}: give a packaged name, a .toml path or a {cls.__name__}")
    if conditions is not None and not isinstance(conditions, (str, Path)):
        raise ParameterError(f"conditions={short_repr(conditions)}: give a .toml path or None")
    if not isinstance(disturbance, (str, Condition)):
        raise ParameterError(f"disturbance={short_repr(disturbance)}: give a condition name or a Condition")
    if side_load_rolling is not None and side_load_rolling not in SIDE_LOAD_ROLLING:
        raise ParameterError(f"side_load_rolling={short_repr(side_load_rolling)}: allowed None (the deck file's) "
                             f"or one of {list(SIDE_LOAD_ROLLING)}")
    return physics_dt, round(ratio)


class TaskCore:
    """N envs of one task on one batched plant (see module docstring)."""

    def __init__(self, task: Task, num_envs: int = 1, *, control_period: float = DEFAULT_CONTROL_PERIOD,
                 physics_dt: float | None = None, aircraft: str | Path | Aircraft = "sh60b",
                 deck: str | Path | Deck = "frigate", disturbance: str | Condition = "calm",
                 conditions: str | Path | None = None, randomisation: Randomisation | dict | None = None,
                 actions: str = "full", switch_time: float = 1.0, reward_weights: dict[str, float] | None = None,
                 max_episode_steps: int | None = None, parallel: bool = False,
                 side_load_rolling: str | None = None, observation_noise: dict[str, float] | None = None,
                 actuation_delay: float | None = None, hangar_shelter: bool | None = None,
                 integrator: str = "rk4") -> None:
        physics_dt, substeps = check_arguments(task, num_envs, control_period, physics_dt, switch_time, integrator,
                                               actions, max_episode_steps, parallel, aircraft, deck, conditions,
                                               disturbance, side_load_rolling)
        self.task = task
        self.num_envs = int(num_envs)
        self.control_period = float(control_period)
        self.substeps = substeps
        self.aircraft = aircraft if isinstance(aircraft, Aircraft) else load_aircraft(aircraft)
        self.deck = deck if isinstance(deck, Deck) else load_deck(deck)
        if side_load_rolling is not None:  # rolling resistance growing with side load (model/tire.py)
            self.deck = self.deck.replace(side_load_rolling=side_load_rolling)
        if hangar_shelter is not None:
            if not isinstance(hangar_shelter, (bool, np.bool_)):
                raise ParameterError(f"hangar_shelter={short_repr(hangar_shelter)}: must be True, False or None (the "
                                     "deck file's)")
            self.deck = self.deck.replace(hangar_shelter=bool(hangar_shelter))
        table = load_conditions(conditions) if conditions is not None else None
        self.condition = get_condition(disturbance, table)
        self.disturbance = self.condition.name
        if isinstance(randomisation, dict):
            randomisation = Randomisation.from_dict(randomisation)
        elif isinstance(randomisation, Randomisation):
            randomisation = randomisation.checked()
        elif randomisation is not None:
            raise ParameterError(f"randomisation={short_repr(randomisation)}: give a dict of (low, high) ranges, a "
                                 "Randomisation or None")
        self.randomisation = randomisation or Randomisation()
        self._check_randomisation()
        self.reward_weights = T.reward_weights(task.reward, reward_weights)
        self._built_weights = dict(self.reward_weights)
        self.actions = actions
        self.action_names = ACTION_SETS[actions]
        self.action_dim = len(self.action_names)
        self.switch_time = float(switch_time)
        self.switch_steps = max(MIN_SWITCH_STEPS, round(self.switch_time / self.control_period))
        steps = round(task.episode_time / self.control_period)
        self.max_episode_steps = int(max_episode_steps) if max_episode_steps is not None else steps
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps!r}: must be at least 1")
        self.plant = Plant(self.aircraft, self.deck, num_envs=self.num_envs, dt=physics_dt, parallel=bool(parallel),
                           integrator=integrator)
        self.n_tires = self.plant.num_tires
        self.n_locks = len(self.aircraft.lock_angles)
        self.observation = ObservationSpec(task.observation, self.plant.tire_names)
        self.obs_dim = self.observation.size
        # disturbances (envs/disturbances.py): the arguments override the condition's, both off by default
        noise = self.condition.observation_noise if observation_noise is None else observation_noise
        where = "observation_noise" if observation_noise is not None else (
            f"condition {self.condition.name!r}: observation_noise")
        self.noise = ObservationNoise(noise, self.observation, where) if noise is not None and noise != {} else None
        if self.noise is not None and not self.noise.active:
            self.noise = None
        delay = self.condition.actuation_delay if actuation_delay is None else actuation_delay
        try:
            delay_steps = check_delay(delay, physics_dt)
        except ParameterError as exc:
            if actuation_delay is not None:
                raise
            raise ParameterError(f"condition {self.condition.name!r}: {exc}") from None
        self.actuation_delay = delay_steps * physics_dt
        self.delay = ActuationDelay(delay_steps, self.substeps, self.num_envs, self.action_dim) if delay_steps else None
        self.episode_cost = np.zeros(self.num_envs)  # s of constraint violation so far (info["episode_cost"])
        self.goal = np.zeros((self.num_envs, Q.NG))
        self.ep = np.zeros((self.num_envs, K.NE + len(task.reward)))
        self.terms = T.compile_terms(task.reward, task.costs, task.failures, self.reward_weights, self.control_period,
                                     self.plant.tire_names)
        self.reward_names = tuple(t.name for t in task.reward)
        self.cost_names = tuple(c.name for c in task.costs)
        self._failure_names = np.array(task.failure_names, dtype=object)
        self.cfg = self._config()
        self.buf = K.empty_arrays(self.num_envs, self.obs_dim, len(self.reward_names), len(self.cost_names))
        self.info_layout = InfoLayout.of(self.n_tires, self.cost_names, self.reward_names)
        self._info_rows = np.zeros((self.num_envs, self.info_layout.size))
        self._one = [np.array([i], dtype=np.int64) for i in range(self.num_envs)]
        self.last_actions = np.zeros((self.num_envs, self.action_dim))
        self.float_on = np.zeros(self.num_envs, dtype=bool)  # the switches' states and the steps each has
        self.locked = np.zeros(self.num_envs, dtype=bool)  # asked to change for
        self.float_count = np.zeros(self.num_envs, dtype=np.int64)
        self.lock_count = np.zeros(self.num_envs, dtype=np.int64)
        self.rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self.needs_reset = np.ones(self.num_envs, dtype=bool)  # stepping an env never reset is an error
        self._all = np.arange(self.num_envs)
        self._randomised = False
        self.start_scale = 1.0  # < 1: start ranges shrunk about their middles (a training-side curriculum)
        self.episode_condition = np.full(self.num_envs, self.condition.name, dtype=object)  # a mixture's draw
        self._refresh_scales()

    # ------------------------------------------------------------------ configuration
    def _check_randomisation(self) -> None:
        """Every randomised parameter checked over its whole box, now rather than at some later draw: the
        aircraft and the deck built at each corner of the ranges (for every component of a mixture, the
        condition's ranges merged with this env's) must pass the files' own checks (validate_aircraft,
        validate_deck: masses, a load in every tire's range, positive friction, ...). The checks are
        monotonic or bilinear in the parameters, so the corners bound every draw."""
        for leaf in leaf_conditions(self.condition):
            r = leaf.randomisation.merged(self.randomisation)
            where = f"randomisation of {self.condition.name!r}" + (f" ({leaf.name})" if leaf is not self.condition
                                                                    else "")
            for k, dx, dy in itertools.product(r.mass_scale or (1.0,), r.cg_offset_x or (0.0,),
                                               r.cg_offset_y or (0.0,)):
                try:
                    a = self.aircraft
                    if r.mass_scale is not None:
                        a = a.replace(helicopter_mass=a.helicopter_mass * k,
                                      helicopter_yaw_inertia=a.helicopter_yaw_inertia * k)
                    a.with_cg_offset(dx, dy).replace()
                except ParameterError as exc:
                    ranges = ", ".join(f"{n} = {getattr(r, n)}" for n in ("mass_scale", "cg_offset_x", "cg_offset_y")
                                       if getattr(r, n) is not None)
                    raise ParameterError(f"{where}: {ranges} reach an invalid aircraft at the corner mass_scale = "
                                         f"{k:g}, cg offset = ({dx:g}, {dy:g}) m: {exc}") from None
            for mu, rr in itertools.product(r.friction or (self.deck.friction,),
                                            r.rolling_resistance or (self.deck.rolling_resistance,)):
                try:
                    self.deck.replace(friction=mu, rolling_resistance=rr)
                except ParameterError as exc:
                    ranges = ", ".join(f"{n} = {getattr(r, n)}" for n in ("friction", "rolling_resistance")
                                       if getattr(r, n) is not None)
                    raise ParameterError(f"{where}: {ranges} reach an invalid deck at friction = {mu:g}, "
                                         f"rolling_resistance = {rr:g}: {exc}") from None

    def _config(self) -> np.ndarray:
        cfg = np.zeros(K.NC)
        cfg[K.C_MAX_STEPS] = self.max_episode_steps
        cfg[K.C_HOLD_STEPS] = max(1, round(self.task.hold_time / self.control_period))
        cfg[K.C_NOMINAL_STEPS] = max(1, round(self.task.episode_time / self.control_period))
        cfg[K.C_NONFINITE_REWARD] = self.terms.nonfinite_reward
        return cfg

    def _refresh_scales(self) -> None:
        """The per-env observation scales, force limits and speed limits from the plant's parameter rows."""
        self.obs_a, self.obs_b = self.observation.scale_arrays(self.plant)
        self.force_limit = self.plant.rsd_max_force.copy()
        self.speed_limit = self.plant.rsd_max_speed.copy()

    def set_reward_weights(self, weights: dict[str, float] | None) -> None:
        """Replace the reward's weights (term name -> weight; the others keep the env's, None: the env's as
        built) from the next step on: a reward schedule for training (agents/callbacks.py RewardSchedule);
        evaluation and benchmarks keep the task's. ParameterError naming a bad term or value."""
        new = T.reward_weights(self.task.reward, {**self._built_weights, **(weights or {})})
        terms = T.compile_terms(self.task.reward, self.task.costs, self.task.failures, new, self.control_period,
                                self.plant.tire_names)
        self.reward_weights = new
        self.terms.reward[...] = terms.reward  # in place: the step reads the same tables
        self.terms = T.CompiledTerms(self.terms.reward, self.terms.costs, self.terms.failures,
                                     terms.nonfinite_reward)
        self.cfg[K.C_NONFINITE_REWARD] = terms.nonfinite_reward

    def set_start_scale(self, scale: float) -> None:
        """Shrink every start range about its middle to `scale` of its width (1: the task's distribution),
        for the envs' next resets: a curriculum for training; evaluation and benchmarks use 1."""
        if finite_number(scale) is None or not 0.0 <= scale <= 1.0:
            raise ParameterError(f"start_scale={short_repr(scale)}: must be a number in [0, 1]")
        self.start_scale = float(scale)

    def _start_range(self, r: tuple[float, float]) -> tuple[float, float]:
        if self.start_scale >= 1.0:
            return r
        mid, half = 0.5 * (r[0] + r[1]), 0.5 * (r[1] - r[0]) * self.start_scale
        return mid - half, mid + half

    def seed(self, seed: int | None, env_ids: np.ndarray) -> None:
        """Seed env i of env_ids with seed + k (k its position), Gymnasium's np_random convention."""
        seed = check_seed(seed)
        for k, i in enumerate(env_ids):
            self.rngs[i] = seeding.np_random(None if seed is None else seed + k)[0]

    # ------------------------------------------------------------------ reset
    def reset_envs(self, env_ids: np.ndarray, options: dict | None = None) -> None:
        """New episodes for env_ids, drawn from each env's own generator (options may pin the start:
        x, y, heading_deg, castor_deg, castor_mode, and the mean wind (wx, wy), deck frame, m/s, without gusts)."""
        start = self.task.start
        options = self.check_reset_options(options)
        randomised = False
        settle: list[int] = []  # envs that start in the equilibrium of their conditions (Start.in_equilibrium)
        for i in env_ids:
            rng = self.rngs[i]
            x = rng.uniform(*self._start_range(start.x))
            y = rng.uniform(*self._start_range(start.y))
            heading = math.radians(rng.uniform(*self._start_range(start.heading_deg)))
            castor = math.radians(rng.uniform(*self._start_range(start.castor_deg)))
            drawn = self.condition.draw(rng, self.randomisation, self.deck.ship_particulars, self.deck.gravity)
            self.episode_condition[i] = drawn.condition
            randomised |= self._apply_parameters(int(i), drawn)
            x = options.get("x", x)
            y = options.get("y", y)
            heading = math.radians(options["heading_deg"]) if "heading_deg" in options else heading
            castor = math.radians(options["castor_deg"]) if "castor_deg" in options else castor
            mode = 0 if self.actions == "rsd" else start.castor_mode  # the reduced problem: castor free
            mode = options.get("castor_mode", mode)
            if mode == 1 and self.n_locks:
                castor = self.aircraft.lock_angles[0] if start.castor_mode == 1 else castor
            wind = options.get("wind", drawn.wind)
            gusts = drawn.gusts if "wind" not in options else None
            self.plant.reset(int(i), x=x, y=y, heading=heading, castor_angle=castor, castor_mode=mode)
            self.plant.set_wind(float(wind[0]), float(wind[1]), env_ids=int(i))
            if gusts is not None:
                self.plant.set_gusts(*gusts, env_ids=int(i))
            if start.in_equilibrium:
                settle.append(int(i))
            gx, gy, gpsi = self.task.goal(x, y, heading, self.deck)
            self.goal[i] = (gx, gy, gpsi, max(abs(gx - x), 1.0))
            self.ep[i] = 0.0
            self.last_actions[i] = 0.0
            self.float_on[i] = False
            self.locked[i] = mode > 0
            self.float_count[i] = 0
            self.lock_count[i] = 0
            self.needs_reset[i] = False
            self.episode_cost[i] = 0.0
        if settle:  # one compiled call for all of them
            self.plant.settle(np.asarray(settle, dtype=np.int64))
        if self.delay is not None:
            self.delay.reset(np.asarray(env_ids, dtype=np.int64))
        self.plant.update_outputs(env_ids)  # the wind in the readout
        if randomised:
            self._refresh_scales()

    def check_reset_options(self, options: Any) -> dict[str, Any]:
        """Reset options checked before any env is touched: known keys; x, y finite with the c.m. in the deck's
        free region; heading_deg, castor_deg finite within +-MAX_ANGLE_DEG; castor_mode an integer 0 (free) ..
        number of lock angles (0 only with actions="rsd"); wind a (wx, wy) pair of finite numbers within
        MAX_WIND_SPEED. Returns them as plain floats and ints."""
        if options is None:
            return {}
        if not isinstance(options, dict):
            raise ParameterError(f"reset options={short_repr(options)}: expected a dict with keys "
                                 f"{list(RESET_OPTIONS)}")
        unknown = sorted(set(options) - set(RESET_OPTIONS), key=str)
        if unknown:
            raise ParameterError(f"reset option {short_repr(unknown[0])}: allowed {sorted(RESET_OPTIONS)}")
        out: dict[str, Any] = {}
        for key in ("x", "y", "heading_deg", "castor_deg"):
            if key in options:
                v = finite_number(options[key])
                if v is None:
                    raise ParameterError(f"reset option {key}={short_repr(options[key])}: must be a finite number")
                if key.endswith("_deg") and abs(v) > MAX_ANGLE_DEG:
                    raise ParameterError(f"reset option {key}={v!r}: must lie in [-{MAX_ANGLE_DEG:g}, "
                                         f"{MAX_ANGLE_DEG:g}]")
                out[key] = v
        if "x" in out or "y" in out:  # the pinned c.m. must be on the deck, whatever the other coordinate draws
            start = self.task.start
            xs = [out["x"]] if "x" in out else start.x
            for cx, cy in itertools.product(xs, [out["y"]] if "y" in out else start.y):
                if not self.deck.contains(cx, cy):
                    raise ParameterError(f"reset options x={options.get('x')!r}, y={options.get('y')!r}: the c.m. "
                                         f"must lie in the free region of the deck {self.deck.name!r} "
                                         f"({self.deck.region_text()})")
        if "castor_mode" in options:
            mode = integer(options["castor_mode"])
            top = 0 if self.actions == "rsd" else self.n_locks
            if mode is None or not 0 <= mode <= top:
                allowed = "0 (free): actions='rsd' keeps the castor free" if top == 0 else \
                    f"an integer 0 (free) to {top} (lock angle k of the aircraft)"
                raise ParameterError(f"reset option castor_mode={short_repr(options['castor_mode'])}: allowed "
                                     f"{allowed}")
            out["castor_mode"] = mode
        if "wind" in options:
            w = options["wind"]
            pair = [finite_number(v) for v in w] if isinstance(w, (list, tuple, np.ndarray)) and len(w) == 2 else None
            if pair is None or None in pair or math.hypot(*pair) > MAX_WIND_SPEED:
                raise ParameterError(f"reset option wind={short_repr(w)}: expected (wx, wy), two finite numbers, m/s, "
                                     f"deck frame, a speed of at most {MAX_WIND_SPEED:g} m/s")
            out["wind"] = (pair[0], pair[1])
        return out

    def _apply_parameters(self, i: int, drawn: EpisodeDisturbance) -> bool:
        """Set env i's aircraft and deck for the episode (deck motion, randomised parameters); True if the
        parameter row changed from the nominal one or was randomised before."""
        deck = self.deck
        if drawn.deck_motion is not None:
            deck = deck.replace(deck_motion=True, **drawn.deck_motion)
        if drawn.ship_motion is not None:
            deck = deck.replace(ship_motion=drawn.ship_motion)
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
        expected = f"({self.num_envs}, {self.action_dim}) {list(self.action_names)} in [-1, 1]"
        a = real_actions(actions, f"numbers of shape {expected}")
        if a.shape != (self.num_envs, self.action_dim):
            raise ParameterError(f"action of shape {a.shape}: expected {expected}")
        bad = ~np.isfinite(a)
        if bad.any():
            env, comp = np.argwhere(bad)[0]
            raise ParameterError(f"action component {comp} ({self.action_names[comp]}) of env {env} is "
                                 f"{a[env, comp]}: actions must be finite numbers in [-1, 1]")
        return np.clip(a, -1.0, 1.0)

    def apply_actions(self, a: np.ndarray) -> None:
        """RSD velocity commands (fractions of the RSD's speed limits) and, with the full action set, the
        float and steer switches (the castor locked at the aircraft's first lock angle, or free)."""
        p = self.plant
        p.set_rsd_velocity(a[:, 0] * self.speed_limit[:, 0], a[:, 1] * self.speed_limit[:, 1])
        if self.actions == "full":
            K.advance_switches(a[:, 2], self.float_on, self.float_count, self.switch_steps, SWITCH_ON, SWITCH_OFF)
            p.set_float(self.float_on)
            if self.n_locks and K.advance_switches(a[:, 3], self.locked, self.lock_count, self.switch_steps,
                                                   SWITCH_ON, SWITCH_OFF):
                p.set_castor_mode(self.locked.astype(np.int64))
        self.last_actions[:] = a

    def step(self, actions: Any) -> None:
        if self.needs_reset.any():
            never = np.flatnonzero(self.needs_reset)
            which = "the env has" if self.num_envs == 1 else f"env(s) {never[:8].tolist()} have"
            raise ResetNeededError(f"{self.task.env_id}: {which} not been reset: call reset() before step()")
        a = self.validate_actions(actions)
        if self.delay is None:
            self.apply_actions(a)
            self.plant.step(self.substeps)
        else:
            self.delay.step(self, a)
        self._evaluate(self._all, False)
        self.episode_cost += self.buf["cost_terms"].sum(axis=1) * self.control_period

    def _evaluate(self, ids: np.ndarray, is_reset: bool) -> None:
        b = self.buf
        quantities = b["quantities"]
        terms = self.terms
        Q.compute(self.plant.readout, self.goal, self.force_limit, self.last_actions, ids, quantities)
        self.task.goal_kernel(quantities, ids, b["potential"], b["goal_met"])
        K.finish_step(quantities, b["potential"], b["goal_met"], self.ep, self.cfg, terms.reward, terms.costs,
                      terms.failures, ids, is_reset, b["reward"], b["terminated"], b["truncated"], b["success"],
                      b["failure"], b["cost_terms"], b["reward_terms"])
        if self.noise is not None:  # noise on what is observed only, from each env's own generator
            quantities = self.noise.apply(quantities, ids, self.rngs)
        observe(quantities, self.observation.quantity_index, self.observation.transform, self.obs_a, self.obs_b,
                ids, b["obs"])

    # ------------------------------------------------------------------ info
    def info_arrays(self, env_ids: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Raw SI quantities, success, failure reason and safety costs for envs (envs/info.py: one compiled pass,
        then fresh arrays, never views of the plant's or the env's state)."""
        ids = self._all if env_ids is None else np.asarray(env_ids, dtype=np.int64)
        self._fill_info(ids)
        return vector_info(self.info_layout, self._info_rows, ids, self._failure_names, self.episode_condition)

    def single_info(self, i: int = 0) -> dict[str, Any]:
        """Env i's info as Python scalars (and arrays for the vector entries): the single env's."""
        self._fill_info(self._one[i])
        return single_info(self.info_layout, self._info_rows[i], self._failure_names, self.episode_condition[i])

    def _fill_info(self, ids: np.ndarray) -> None:
        b = self.buf
        fill_info(self.plant.readout, self.plant.q, b["success"], b["failure"], b["cost_terms"], b["reward_terms"],
                  self.episode_cost, self.n_tires, ids, self._info_rows)

    def decode_observation(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Task quantities (SI) of all envs recovered from a batch of their observations (observation.py)."""
        return self.observation.decode(obs, self.obs_a, self.obs_b)

    def describe(self) -> dict[str, Any]:
        return {"task": self.task.env_id, "episode_time": self.task.episode_time,
                "reward_weights": dict(self.reward_weights), "randomisation": asdict(self.randomisation),
                "control_period": self.control_period, "physics_dt": self.plant.dt, "integrator": self.plant.integrator,
                "disturbance": self.disturbance, "actions": self.actions, "switch_time": self.switch_time,
                "max_episode_steps": self.max_episode_steps, "observation": list(self.observation.columns),
                "observation_noise": self.noise.std if self.noise else {}, "actuation_delay": self.actuation_delay,
                "cost_budget": self.task.cost_budget}
