"""Task quantities: the plant's readout (heliman_env.model.readout) extended by the quantities that depend on
the task's goal and on the episode, one row per env, SI units.

Every task computes its shaping potential and its success condition from these rows, and every
observation feature is a transform of one of them (observation.py). Their column indices are module
constants named after the quantity (`quantities.HEADING_ERROR`, and the readout's own `quantities.SPEED`
...), so compiled task kernels read them by name.
"""

from __future__ import annotations

from ..model import readout as R
from ..model._jit import jit
from ..model.castor import wrap_angle
from ..model.geometry import OFF_DECK_OBSTACLES

TASK_QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("x_to_goal", "m", "goal x minus c.m. x, deck frame"),
    ("y_to_goal", "m", "goal y minus c.m. y, deck frame"),
    ("probe_lateral", "m", "probe y minus goal y, deck frame"),
    ("axle_lateral", "m", "main-axle centre y minus goal y, deck frame"),
    ("heading_error", "rad", "heading minus goal heading, wrapped to [-pi, pi)"),
    ("goal_distance", "m", "fore-aft distance from the start to the goal (at least 1 m): the scale of progress"),
    ("elapsed", "-", "control steps taken / the task's episode time in control steps"),
    ("hold", "-", "control steps the goal has held / the steps the task requires"),
    ("probe_force_fraction", "-", "probe force magnitude / the RSD's force limit"),
    ("rsd_command_squared", "-", "the RSD velocity commands' squared magnitude, as fractions of the speed limits"),
    ("deck_edge_contact", "-", "1 while the folded outline touches or crosses a deck edge"),
    ("hangar_contact", "-", "1 while the folded outline touches or crosses the hangar face or a hangar wall"),
    ("peak_probe_force_fraction", "-", "the largest probe force over the last step's physics steps / the RSD's "
     "force limit"),
    ("episode_peak_force_fraction", "-", "the largest probe force of the episode so far / the RSD's force limit"),
)
"""(name, unit, meaning) of the task-dependent columns, which follow the readout's NR columns."""

for _k, _m in enumerate(R.MEASUREMENTS):
    globals()[_m[0].upper()] = _k
SIDE_FORCE_RATIO = R.SIDE_FORCE_RATIO
SLIDING = R.SLIDING
(X_TO_GOAL, Y_TO_GOAL, PROBE_LATERAL, AXLE_LATERAL, HEADING_ERROR, GOAL_DISTANCE, ELAPSED, HOLD, PROBE_FORCE_FRACTION,
 RSD_COMMAND_SQUARED, DECK_EDGE_CONTACT, HANGAR_CONTACT, PEAK_PROBE_FORCE_FRACTION,
 EPISODE_PEAK_FORCE_FRACTION) = range(R.NR, R.NR + 14)
NQ = R.NR + len(TASK_QUANTITIES)
assert [m[0].upper() for m in TASK_QUANTITIES] == [
    "X_TO_GOAL", "Y_TO_GOAL", "PROBE_LATERAL", "AXLE_LATERAL", "HEADING_ERROR", "GOAL_DISTANCE", "ELAPSED", "HOLD",
    "PROBE_FORCE_FRACTION", "RSD_COMMAND_SQUARED", "DECK_EDGE_CONTACT", "HANGAR_CONTACT", "PEAK_PROBE_FORCE_FRACTION",
    "EPISODE_PEAK_FORCE_FRACTION"]

# Per-env goal row (set at reset): the goal pose and the fore-aft distance to it from the start.
GOAL_X, GOAL_Y, GOAL_HEADING, GOAL_START_DISTANCE = 0, 1, 2, 3
NG = 4


def names(tire_names: tuple[str, ...] | list[str]) -> list[str]:
    """Every quantity column's name for a plant with these tires."""
    return [*R.column_names(tire_names), *(m[0] for m in TASK_QUANTITIES)]


def index(name: str, tire_names: tuple[str, ...] | list[str] = ()) -> int:
    """Column of a quantity by name (ValueError naming the allowed ones)."""
    all_names = names(tire_names)
    if name not in all_names:
        raise ValueError(f"unknown task quantity {name!r}: allowed {all_names}")
    return all_names.index(name)


@jit
def compute(readout, goal, force_limit, actions, env_ids, quantities):
    """Rows env_ids of `quantities`: the readout row followed by the goal-relative quantities, the probe
    force as a fraction of each env's RSD force limit, the squared RSD command of `actions` (the last
    actions, fractions of the speed limits) and the outline's contacts (elapsed, hold and the episode's peak
    force are left to the episode bookkeeping of kernels.finish_step)."""
    for i in env_ids:
        r = readout[i]
        q = quantities[i]
        for k in range(R.NR):
            q[k] = r[k]
        g = goal[i]
        q[X_TO_GOAL] = g[GOAL_X] - r[R.X]
        q[Y_TO_GOAL] = g[GOAL_Y] - r[R.Y]
        q[PROBE_LATERAL] = r[R.PROBE_Y] - g[GOAL_Y]
        q[AXLE_LATERAL] = r[R.MAIN_AXLE_Y] - g[GOAL_Y]
        q[HEADING_ERROR] = wrap_angle(r[R.HEADING] - g[GOAL_HEADING])
        q[GOAL_DISTANCE] = g[GOAL_START_DISTANCE]
        q[PROBE_FORCE_FRACTION] = r[R.PROBE_FORCE] / force_limit[i]
        q[PEAK_PROBE_FORCE_FRACTION] = r[R.PEAK_PROBE_FORCE] / force_limit[i]
        command = 0.0
        for k in range(2):
            command += actions[i, k] * actions[i, k]
        q[RSD_COMMAND_SQUARED] = command
        touching = r[R.CLEARANCE] <= 0.0
        deck_edge = r[R.CLEARANCE_OBSTACLE] < OFF_DECK_OBSTACLES
        q[DECK_EDGE_CONTACT] = 1.0 if touching and deck_edge else 0.0
        q[HANGAR_CONTACT] = 1.0 if touching and not deck_edge else 0.0
