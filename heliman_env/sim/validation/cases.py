"""The paper's six full-scale validation cases (Linn and Langlois 2006, section III.C): loading and running.

The cases are shipped as scenario files with synthetic control tables (heliman_env/data/validation/caseN.toml
and caseN.csv; the measured inputs are not published, benchmarks/make_validation_cases.py writes the tables).
`simulate_case` runs one case and summarises it; the checks on the run are in `checks.py`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

import numpy as np

from ...errors import NonFiniteError
from ...model import load_aircraft, load_deck
from ...model.params import Deck, ParameterError
from ..scenario import ControlSpec, Scenario, build_plant, load_scenario
from ..simulate import nonfinite_message, run_scenario

KINDS = ("behaviour", "hand", "consistency", "input")
"""The kinds of check, in the order the page lists them (module docstring)."""


@dataclass
class Check:
    """One expectation from the paper's description, evaluated on the run, with what kind of test it is."""

    text: str
    value: str
    passed: bool
    kind: str = "behaviour"

    def __post_init__(self) -> None:
        self.passed = bool(self.passed)  # the expressions give numpy bools; summary.json wants JSON booleans
        if self.kind not in KINDS:
            raise ValueError(f"check kind {self.kind!r}: allowed {list(KINDS)}")


CASES = (1, 2, 3, 4, 5, 6)
SHORT_FRACTION = 0.1
"""--short runs each case for this fraction of its duration (CI smoke run; no checks, no docs)."""

AXLE_FRICTION_MU = 0.3
"""mu_a of Eq 42 for the side-load runs of cases 1 and 2 (Fig 25). The paper fitted its value to the measured x
force, which is not published; 0.3 (steel on bronze, lubricated-to-dry) is an illustration, not a fit."""

SIDE_LOAD_MODELS = ("axle", "quadratic")
"""The side-load rolling-resistance models each side-load run of cases 1 and 2 is repeated with (the plain run
has the deck file's "none")."""

BREAKAWAY_SENSITIVITY = (0.0025, 0.005, 0.02)
"""m: the pre-rolling breakaway distances case 1 is also run with (the deck file's is 0.01 m), with and without
Eq 42: case 1's x force is set by the pre-rolling stiffness mu_rr F_z / x_b, which no source gives."""

CASE2_VARIANTS = ("held", "misaligned")
"""Case 2's runs without float (scenario files case2_held.toml, case2_misaligned.toml): the claw steered
along the heading, and its path 1 deg off it."""

TITLES = {
    1: "Case 1: lateral stiffness",
    2: "Case 2: traversing while yawed, castor locked",
    3: "Case 3: yawing to 90 deg from aligned",
    4: "Case 4: yawing back to aligned from 90 deg using free float",
    5: "Case 5: rotating the castor by 180 deg",
    6: "Case 6: traversing with lateral tire deflections and a tail probe",
}

History = dict[str, np.ndarray]
"""A run's time history: column name -> values at the output rows (the history.csv columns, SI)."""


def validation_folder() -> Path:
    """The packaged folder of the case files."""
    return Path(str(resources.files("heliman_env") / "data" / "validation"))


def load_case(n: int) -> Scenario:
    """The scenario of validation case n."""
    if n not in CASES:
        raise ParameterError(f"validation case {n}: allowed {list(CASES)}")
    return load_scenario(validation_folder() / f"case{n}.toml")


@dataclass
class CaseResult:
    """One case's run: its history, the extra runs of case 1, the checks and the summary figures."""

    number: int
    scenario: Scenario
    history: History
    tire_names: tuple[str, ...]
    extras: dict[str, History] = field(default_factory=dict)
    checks: list[Check] = field(default_factory=list)
    summary: dict[str, float] = field(default_factory=dict)
    wall: float = 0.0  # s of wall-clock time for the case's runs


def row_at(h: History, t: float) -> int:
    """The index of the output row nearest time t (s)."""
    return int(np.argmin(np.abs(h["t"] - t)))


def value_at(h: History, column: str, t: float) -> float:
    """The value of a column at the output row nearest time t (s)."""
    return float(h[column][row_at(h, t)])


def time_window(h: History, t0: float, t1: float) -> np.ndarray:
    """Boolean mask of the output rows with t0 <= t <= t1 (s), both ends included."""
    return (h["t"] >= t0 - 1e-9) & (h["t"] <= t1 + 1e-9)


def _run(scenario: Scenario, duration: float | None = None, deck: Deck | None = None) -> History:
    """The history of a scenario run (for `duration` s if given), on `deck` instead of its own if given."""
    plant = build_plant(scenario, deck=deck)
    _, rec = run_scenario(scenario, duration=duration, progress=False, plant=plant)
    if rec.nonfinite is not None:
        raise NonFiniteError(f"{scenario.source}: {nonfinite_message(rec, 'its history')}")
    return rec.to_arrays()


def _tire_names(scenario: Scenario) -> tuple[str, ...]:
    """The tire names of the scenario's aircraft, in the history's column order."""
    return tuple(t.name for t in load_aircraft(scenario.resolve(scenario.aircraft)).tires)


def balance_demo_scenario(case1: Scenario) -> Scenario:
    """Fig 23: the main tires start with opposite deflections of different magnitude (+6 mm, -2 mm), the
    claw floats laterally and nothing else moves; the aircraft shifts until the two balance."""
    return replace(case1, name="case1-balance", description="Fig 23: balancing of unequal main tire deflections",
                   duration=10.0, initial=replace(case1.initial, tire_deflections=(0.006, -0.002, 0.0, 0.0)),
                   control=ControlSpec("constant", (0.0, 0.0), True))


def load_variant(name: str) -> Scenario:
    """A variant scenario of a validation case (heliman_env/data/validation/NAME.toml, e.g. case2_held)."""
    return load_scenario(validation_folder() / f"{name}.toml")


def side_load_deck(scenario: Scenario, model: str, **changes: float) -> Deck:
    """The scenario's deck with the side-load rolling-resistance model `model` (Eq 42 at AXLE_FRICTION_MU)."""
    return load_deck(scenario.resolve(scenario.deck)).replace(side_load_rolling=model, axle_friction=AXLE_FRICTION_MU,
                                                              **changes)


def simulate_case(n: int, short: bool = False) -> CaseResult:
    """Run validation case n (with short: SHORT_FRACTION of its duration) and summarise it. Cases 1 and 2 are
    also run with each side-load model (extras "axle", "quadratic"); case 1, unless short, with the breakaway
    distances of BREAKAWAY_SENSITIVITY ("xb_<mm>", "xb_<mm>_axle") and the Fig 23 balance demonstration
    ("balance"); case 2 without float (CASE2_VARIANTS, each also with the side-load models, "held_axle" ...).
    No checks."""
    scenario = load_case(n)
    duration = scenario.duration * SHORT_FRACTION if short else None
    t0 = time.perf_counter()
    h = _run(scenario, duration)
    result = CaseResult(n, scenario, h, _tire_names(scenario))
    runs: list[tuple[str, Scenario]] = [("", scenario)]
    if n == 2:
        runs += [(f"{v}", load_variant(f"case2_{v}")) for v in CASE2_VARIANTS]
    if n in (1, 2):
        for prefix, sc in runs:
            if prefix:
                result.extras[prefix] = _run(sc, duration)
            for model in SIDE_LOAD_MODELS:
                key = f"{prefix}_{model}" if prefix else model
                result.extras[key] = _run(sc, duration, side_load_deck(sc, model))
    if n == 1 and not short:
        for xb in BREAKAWAY_SENSITIVITY:
            key = f"xb_{xb * 1e3:g}"
            result.extras[key] = _run(scenario, duration, side_load_deck(scenario, "none", rolling_breakaway=xb))
            result.extras[f"{key}_axle"] = _run(scenario, duration,
                                                side_load_deck(scenario, "axle", rolling_breakaway=xb))
        result.extras["balance"] = _run(balance_demo_scenario(scenario))
    result.wall = time.perf_counter() - t0
    result.summary = summarise(h)
    return result


def summarise(h: History) -> dict[str, float]:
    """The headline figures of a run (kN, deg, m, mm, s as the keys say)."""
    force = np.hypot(h["probe_fx"], h["probe_fy"])
    k = int(np.argmax(force))
    return {
        "duration_s": float(h["t"][-1]),
        "peak_probe_force_kN": float(force[k] / 1e3),
        "peak_probe_force_time_s": float(h["t"][k]),
        "peak_probe_fy_h_kN": float(h["probe_fy_h"][np.argmax(np.abs(h["probe_fy_h"]))] / 1e3),
        "peak_probe_fx_h_kN": float(h["probe_fx_h"][np.argmax(np.abs(h["probe_fx_h"]))] / 1e3),
        "initial_heading_deg": float(np.degrees(h["psi"][0])),
        "final_heading_deg": float(np.degrees(h["psi"][-1])),
        "final_castor_deg": float(np.degrees(h["castor"][-1])),
        "final_x_m": float(h["x"][-1]),
        "final_y_m": float(h["y"][-1]),
        "force_limited_rows": int(np.sum(h["force_limited"] > 0.5)),
        "max_main_tire_deflection_mm": float(1e3 * max(np.max(np.abs(h["main_left_dy"])),
                                                        np.max(np.abs(h["main_right_dy"])))),
    }
