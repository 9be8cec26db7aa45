"""Disturbances a controller must survive, besides wind and deck motion: observation noise and actuation
delay. Both are off by default; an env gets them from its condition (heliman_env/data/conditions.toml keys
`observation_noise` and `actuation_delay_s`) or from its arguments, which override the condition's.

Observation noise: Gaussian, zero mean, a standard deviation in SI units per observed task quantity
(quantities.py: "heading_error" in rad, "probe_lateral" in m, "probe_fy_h" in N ...; a per-tire quantity
such as "side_force_ratio" noises every tire's column). A quantity the env's observation does not read at
all (another task version's, such as the v2 tasks' deck forces on a v1 task) is skipped; a name that is no
quantity, or one the observation reads without noise (time, hold, the switch flags), is an error.
The noise is added to a copy of the task quantities that the observation is computed from, so the reward,
success, costs and `info` (the ground truth) are unaffected. Each env draws its noise from its own seeded
generator after the step, so a seed reproduces the noisy observations bit for bit, in a single env and in any
sub-env of a vector env alike.

Actuation delay: the RSD commands and switch positions of a step take effect `actuation_delay` seconds
later, a whole number of physics steps (not control periods: any delay below the control period is
allowed, and the delay does not change when the control period does). Within a control period the plant
then runs the remaining physics steps of the previous effective action, applies the delayed one and runs
the rest; until an env's first delayed action arrives after a reset its RSD holds still.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..model import readout as R
from ..model.params import ParameterError, finite_number, short_repr
from . import quantities as Q
from .observation import FEATURES

NOISELESS_TRANSFORMS = ("flag",)
"""Features whose quantity takes no noise: switch and lock states are known exactly."""
NOISELESS_QUANTITIES = ("elapsed", "hold")
"""Bookkeeping quantities of the episode: not measurements."""


def noisy_quantities(spec: Any) -> dict[str, list[int]]:
    """The observed task quantities that may take noise (name -> quantity columns; a per-tire quantity
    maps to one column per tire)."""
    out: dict[str, list[int]] = {}
    for f in spec.features:
        if f.transform in NOISELESS_TRANSFORMS or f.quantity in NOISELESS_QUANTITIES:
            continue
        if f.per_tire:
            out[f.quantity] = [Q.index(f"{f.quantity}_{t}", spec.tire_names) for t in spec.tire_names]
        else:
            out.setdefault(f.quantity, [Q.index(f.quantity, spec.tire_names)])
    return out


class ObservationNoise:
    """Gaussian noise (SI standard deviations per observed quantity) on the quantities an observation is
    made from (see the module docstring)."""

    def __init__(self, std: dict[str, float], spec: Any, where: str = "observation_noise") -> None:
        if not isinstance(std, dict):
            raise ParameterError(f"{where}={std!r}: a table of observed quantity = standard deviation (SI)")
        allowed = noisy_quantities(spec)
        observed = {f.quantity for f in spec.features}
        known = {f.quantity for f in FEATURES}  # what any observation of the feature catalogue reads
        columns: list[int] = []
        sigmas: list[float] = []
        for name, value in std.items():
            # one conditions file serves every task: a quantity that another task's observation takes noise
            # on (the v2 tasks' deck forces) is skipped by an observation that does not read it at all
            skipped = name not in allowed and name in known and name not in observed
            if name not in allowed and not skipped:
                raise ParameterError(f"{where}: {name!r} is not an observed quantity that takes noise; allowed "
                                 f"{sorted(allowed)}")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value)
                                                                                  and value >= 0):
                raise ParameterError(f"{where}: {name} = {value!r}: a standard deviation >= 0 in SI units")
            if value > 0 and not skipped:
                columns += allowed[name]
                sigmas += [float(value)] * len(allowed[name])
        self.std = {k: float(v) for k, v in std.items()}
        self.columns = np.array(columns, dtype=np.int64)
        self.sigma = np.array(sigmas)

    @property
    def active(self) -> bool:
        return self.columns.size > 0

    def apply(self, quantities: np.ndarray, ids: np.ndarray, rngs: list[np.random.Generator]) -> np.ndarray:
        """A copy of `quantities` with noise on rows ids, each env's draws from its own generator."""
        noisy = quantities.copy()
        for i in ids:
            noisy[i, self.columns] += self.sigma * rngs[i].standard_normal(self.columns.size)
        return noisy


MAX_DELAY = 10.0
"""Longest actuation delay, s: far beyond any actuator's latency (the shipped conditions use 0.2 s); the env
queues one action per control period of it."""


def check_delay(delay: Any, physics_dt: float, where: str = "actuation_delay") -> int:
    """The delay in physics steps (ValueError unless it is a whole number from 0 to MAX_DELAY s of physics
    steps)."""
    if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not (
            finite_number(delay) is not None and 0 <= delay <= MAX_DELAY):
        raise ParameterError(f"{where}={short_repr(delay)}: a delay from 0 to {MAX_DELAY:g} s")
    steps = delay / physics_dt
    if abs(steps - round(steps)) > 1e-6:
        raise ParameterError(f"{where}={delay!r} s: must be a whole number of physics steps of {physics_dt} s "
                         f"(e.g. {round(steps) * physics_dt:g} s)")
    return round(steps)


_FLAG_COLUMNS = (R.FORCE_LIMITED, R.TRAVEL_LIMIT_HIT, R.LOCK_OVERLOAD, R.PEAK_PROBE_FORCE)


class ActuationDelay:
    """Actions queued and applied `steps` physics steps after they were given (see the module docstring)."""

    def __init__(self, steps: int, substeps: int, num_envs: int, action_dim: int) -> None:
        self.steps = int(steps)
        self.substeps = int(substeps)
        self.whole, self.split = divmod(self.steps, self.substeps)  # control periods, physics steps
        self.queue = np.zeros((self.whole + 1, num_envs, action_dim))  # queue[k]: given k periods ago

    @property
    def seconds_per_step(self) -> int:
        return self.steps

    def reset(self, env_ids: np.ndarray) -> None:
        """No command pending for freshly reset envs: their RSD holds still until their first one arrives."""
        self.queue[:, env_ids] = 0.0

    def pending(self, env_ids: np.ndarray) -> np.ndarray:
        """The actions given but not yet due, in the order they take effect (the first in the coming period,
        `split` steps into it): shape (len(env_ids), whole, action_dim)."""
        return np.transpose(self.queue[self.whole - 1 :: -1, env_ids], (1, 0, 2)) if self.whole else (
            np.zeros((len(env_ids), 0, self.queue.shape[2])))

    def step(self, core: Any, actions: np.ndarray) -> None:
        """One control period of `core` with `actions` given now."""
        self.queue = np.roll(self.queue, 1, axis=0)
        self.queue[0] = actions
        due = self.queue[self.whole].copy()  # given `whole` periods ago: takes effect `split` steps into this one
        plant = core.plant
        flags = None
        if self.split:
            plant.step(self.split)  # the previous effective action, still set
            flags = plant.readout[:, _FLAG_COLUMNS].copy()
        core.apply_actions(due)
        plant.step(self.substeps - self.split)
        if flags is not None:  # a limit that acted, or a peak force, in the first part of the period counts
            plant.readout[:, _FLAG_COLUMNS] = np.maximum(plant.readout[:, _FLAG_COLUMNS], flags)
