"""The Gymnasium docstring of every task's env classes (and so of docs/environments.md), built from the task
definition and the declarative action and observation specifications: one source for each table."""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from .core import DEFAULT_CONTROL_PERIOD
from .observation import OBS_BOUND, ObservationSpec

if TYPE_CHECKING:
    from .task import Task

ACTION_TABLE = [
    ("0", "rsd_vx", "fore-aft RSD claw velocity command (deck x)", "m/s", "x RSD max speed x (0.25 on the frigate)"),
    ("1", "rsd_vy", "lateral RSD claw velocity command (deck y, to port)", "m/s",
     "x RSD max speed y (0.10 on the frigate)"),
    ("2", "float", "float switch: > 0.5 asks to engage the lateral float, < -0.5 to release it", "-", "switch"),
    ("3", "steer", "steer switch: > 0.5 asks to lock the tail wheel (first lock angle), < -0.5 to free it", "-",
     "switch"),
]


def table(rows: list[tuple[str, ...]], header: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def action_space_doc() -> str:
    return ("`Box(-1, 1, (4,), float32)` (`actions=\"full\"`, the default) or `Box(-1, 1, (2,), float32)` "
            "(`actions=\"rsd\"`: the two velocity commands only, the castor free and float off throughout); "
            "out-of-range values are clipped, NaN or inf raise ValueError naming the component. A switch is a "
            "position: the state it asks for is taken once the position has asked for it for `switch_time` "
            "(1 s, at least 4 control periods); between -0.5 and 0.5 the state holds, so zero-mean exploration "
            "noise does not toggle it. `heliman_env.envs.wrappers.JoystickActions` (and `JoystickVectorActions`) "
            "give the paper's Fig 14 joystick instead: components 0 and 1 become joystick axes (fore-aft ramp "
            "beyond a 0.1 deadband, lateral on/off beyond it).\n\n"
            + table(ACTION_TABLE, ("index", "name", "meaning", "units", "scale")))


@cache
def _default_tires() -> tuple[str, ...]:
    from ..model import load_aircraft

    return tuple(t.name for t in load_aircraft().tires)


def observation_space_doc(task: Task) -> str:
    spec = ObservationSpec(task.observation, _default_tires())
    per_tire = sum(f.per_tire for f in spec.features)
    fixed = len(spec.features) - per_tire
    size = f"{fixed} + tires" if per_tire else str(fixed)
    return (f"`Box(-{OBS_BOUND:g}, {OBS_BOUND:g}, ({size},), float32)` ({spec.size} for the default aircraft), never "
            "NaN or inf; values are scaled to about [-1, 1] and clipped to +-10. Raw SI values are in `info`; "
            "`env.unwrapped.core.decode_observation(obs)` turns a batch back into SI quantities.\n\n"
            + table(spec.table_rows(), ("index", "name", "meaning", "units before scaling", "scale")))


PAYS_TEXT = {"potential": "per step", "per_second": "per s", "per_step": "per step",
             "on_success": "once, on success", "on_failure": "once, on failure"}


def reward_doc(task: Task) -> str:
    """The reward section: one row per declared term (terms.py), then the costs and the failures."""
    rows = [(f"`{t.name}`", "+" if t.sign > 0 else "-", f"{t.weight:g}", PAYS_TEXT[t.pays], t.formula(), t.meaning)
            for t in task.reward]
    costs = [(f"`cost_{c.name}`", f"`{c.condition.text()}`", c.meaning) for c in task.costs]
    failures = [("`numerical`", "the plant state is not finite (checked first)")]
    failures += [(f"`{f.name}`", f"`{f.condition.text()}`: {f.meaning}") for f in task.failures]
    return ("The reward of a step is the sum of the task's terms, each its weight times its magnitude, added "
            "(+) or subtracted (-); a per-second term is a rate of simulated time, so the reward does not "
            "change with the control period. Each term of the step is `info[\"reward_<term>\"]`, signed: they "
            "add up to the reward (a step whose sum is not finite pays minus the failure weight). Weights are "
            "overridable by name with `reward_weights={...}`.\n\n"
            + table(rows, ("term", "sign", "weight", "paid", "magnitude", "why"))
            + "\n\nCosts (safe RL): `info[\"cost\"]` counts the constraint violations of the step, each also as "
            "`info[\"cost_<name>\"]` (1 while its condition holds); `info[\"episode_cost\"]` is their sum times "
            f"the control period so far (s of violation), to hold against the task's cost budget of "
            f"{task.cost_budget:g} s (docs/control.md).\n\n"
            + table(costs, ("info key", "1 while", "meaning"))
            + "\n\nFailures, in the order they are checked (`info[\"failure\"]` names the first that holds):\n\n"
            + table(failures, ("failure", "condition")))


def conditions_doc() -> str:
    """The `disturbance` argument's list, from the packaged conditions file."""
    from .conditions import load_conditions

    return "\n".join(f"  - \"{name}\": {c.description}" for name, c in load_conditions().items())


ARGUMENTS_DOC = """- `render_mode`: None, "rgb_array" or "human" (single env; the vector env renders rgb_array frames).
- `control_period` (the task's default, below): time between actions; `integrator` ("rk4", the default,
  or "adaptive": error-controlled RK4 steps within each physics step, docs/model.md "Integration") and
  `physics_dt` (its step: 0.01 s for rk4, 0.1 s for adaptive; control_period must be a whole multiple). The
  episode lasts the task's episode time whatever the control period.
- `aircraft` ("sh60b"), `deck` ("frigate"): packaged names, .toml paths or `Aircraft`/`Deck` objects.
- `disturbance`: a condition of heliman_env/data/conditions.toml (or of the file `conditions`):
{conditions}
- `conditions`: a conditions TOML file of your own (default: the packaged one).
- `observation_noise`: dict of observed task quantity -> standard deviation in its SI unit (e.g.
  `{"heading_error": 0.002}`): Gaussian noise on the observation only (not on `info`, the reward or the
  plant), from each env's seeded generator; `actuation_delay`: s, a whole number of physics steps, by which
  the actions take effect late. Both default to the condition's (off for calm, windy, sea_state, mixed).
- `randomisation`: dict of (low, high) ranges: mass_scale, cg_offset_x, cg_offset_y, friction,
  rolling_resistance (overriding the condition's, key by key).
- `actions`: "full" (RSD velocities, float and steer switches) or "rsd" (the velocities only; the castor free
  and float off throughout); `switch_time` (1.0 s): how long a switch position must ask for a change.
- `side_load_rolling` (None: the deck file's, "none"): rolling resistance growing with side load, "none",
  "axle" (Eq 42) or "quadratic" (c_q F_y^2 / N), with the deck file's coefficients (docs/model.md, "Tire").
- `reward_weights`: dict of reward term name -> weight, overriding the task's declared weights (Rewards).
- `max_episode_steps`: truncation horizon (default: the task's episode time / control_period).
- `parallel` (False): share the plant step among numba's threads (worth it for large N on an idle
  machine; results are the same bit for bit, each aircraft being computed independently).
- Reset options: `x`, `y` (m), `heading_deg`, `castor_deg`, `castor_mode` pin the start; `wind` = (wx, wy)
  sets a steady mean wind (deck frame, m/s) in place of the condition's. Seeds are integers >= 0 or None.
- Every argument, option, seed and action is checked where it enters (docs/security.md): a bad one raises
  `heliman_env.errors.HeliManInputError` (a ValueError) naming it, its value and what is allowed; the
  randomisation ranges are checked over their whole box when the env is built (the aircraft and deck at
  every corner must pass the files' own checks); stepping before the first reset raises `ResetNeededError`."""


def env_docstring(task: Task) -> str:
    """The sections of Gymnasium's env docstring (Description ... Version History) for a task."""
    d = task.docs
    period = task.defaults.get("control_period", DEFAULT_CONTROL_PERIOD)
    steps = round(task.episode_time / period)
    return f"""

## Description
{d.description.strip()}

## Action Space
{action_space_doc()}

## Observation Space
{observation_space_doc(task)}

## Rewards
{reward_doc(task)}

The shaping potential is {d.potential.strip()}

## Starting State
{d.starting_state.strip()}

## Episode End
{d.episode_end.strip()} Truncation: {task.episode_time:g} s ({steps} steps at the default control period of
{period:g} s). `info["is_success"]` and `info["failure"]` tell which.

## Arguments
{ARGUMENTS_DOC.replace("{conditions}", conditions_doc())}
Defaults of this task: {", ".join(f"`{k}={v!r}`" for k, v in task.defaults.items()) or "none beyond the above"}.

## Version History
{d.version_history.strip()}
"""
