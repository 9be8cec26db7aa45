"""Property: every aircraft, deck, scenario or conditions file, however mangled, either loads into something
that integrates to finite numbers, or raises the project's input error (ParameterError) naming the file and
the field. Files are the packaged ones, parsed, with one to three keys replaced, removed or added; and raw
bytes for the TOML reader itself."""

from __future__ import annotations

import copy
import math
from dataclasses import fields, is_dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from heliman_env.envs.conditions import _parse_file
from heliman_env.envs.registry import ENV_CLASSES
from heliman_env.errors import HeliManInputError
from heliman_env.model import ParameterError
from heliman_env.model.params import parse_aircraft, parse_deck, tomllib
from heliman_env.model.params.schema import read_toml_file
from heliman_env.sim.scenario import build_plant, parse_scenario
from heliman_env.sim.simulate import run_scenario, source_for
from tests.fuzz.strategies import fuzz_settings, get, mutated

DATA = Path(str(resources.files("heliman_env") / "data"))
SOURCE = "fuzz.toml"
# Checks that judge a combination of fields name what they found (a tire's load, the gear, the travel...)
# rather than each field: an error of theirs names one of these instead.
DERIVED = ("static load", "Smiley-Horne", "collinear", "support triangle", "tire", "station", "RSD travel",
           "free region", "outline", "hangar", "below", "first value", "home position", "lock angle", "stiffness",
           "deck_motion", "wind")


def packaged(kind: str, name: str) -> dict[str, Any]:
    return tomllib.loads((DATA / kind / f"{name}.toml").read_text())


def numeric_paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Paths to every number of a document, list elements included."""
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in numeric_paths(v, (*prefix, k))]
    if isinstance(data, list):
        return [p for i, v in enumerate(data) for p in numeric_paths(v, (*prefix, i))]
    return [prefix] if isinstance(data, (int, float)) and not isinstance(data, bool) else []


@st.composite
def rescaled(draw: st.DrawFn, base: dict[str, Any]) -> tuple[dict[str, Any], list[tuple]]:
    """The document with 1-4 of its numbers scaled by 0.2 .. 5, negated or zeroed: mostly files that still
    load, so that what is accepted is run."""
    data = copy.deepcopy(base)
    paths = draw(st.lists(st.sampled_from(numeric_paths(data)), min_size=1, max_size=4, unique=True))
    for path in paths:
        parent = get(data, path[:-1])
        factor = draw(st.one_of(st.floats(min_value=0.2, max_value=5.0), st.sampled_from([0.0, -1.0])))
        parent[path[-1]] = float(parent[path[-1]]) * factor if parent[path[-1]] else factor - 1.0
    return data, [tuple(p for p in path if not isinstance(p, int)) for path in paths]


def names_the_field(message: str, paths: list[tuple]) -> bool:
    parts = {str(p) for path in paths for p in path if not isinstance(p, int)}
    return SOURCE in message and (any(p in message for p in parts) or any(w in message for w in DERIVED))


def all_finite(obj: Any) -> bool:
    """Every number in a (nested) dataclass is finite."""
    if is_dataclass(obj):
        return all(all_finite(getattr(obj, f.name)) for f in fields(obj))
    if isinstance(obj, (tuple, list)):
        return all(all_finite(v) for v in obj)
    if isinstance(obj, float):
        return math.isfinite(obj)
    return True


TOW = parse_scenario({"duration": 5.0, "initial": {"heading_deg": 10.0, "castor_deg": 30.0},
                      "control": {"type": "constant", "rsd_velocity": [0.2, 0.05], "float": False}}, "tow.toml")
"""A tow with the castor free and swinging, as the fuzzed aircraft and decks are run."""


def runs(aircraft: Any = None, deck: Any = None) -> None:
    """A 5 s tow (TOW) of this aircraft or on this deck through the simulator: its history holds
    finite numbers only, or the run stopped with the project's input error (NonFiniteError) at the first
    non-finite step, keeping only finite rows."""
    scenario = TOW
    try:
        plant = build_plant(scenario, aircraft=aircraft, deck=deck)
    except HeliManInputError as exc:  # the scenario's start does not fit this deck (the claw off its travel ...)
        event("scenario does not fit")
        assert "tow.toml" in str(exc), str(exc)
        return
    _, rec = run_scenario(scenario, duration=5.0, progress=False, plant=plant)
    h = rec.to_arrays()
    assert all(np.isfinite(v).all() for v in h.values())
    if rec.nonfinite is not None:
        event("run stopped: non-finite")
        assert rec.count == len(h["t"]) and rec.nonfinite["t"] > 0


AIRCRAFT = packaged("aircraft", "sh60b")
DECK = packaged("decks", "frigate")


@fuzz_settings(300)
@given(st.one_of(mutated(AIRCRAFT), rescaled(AIRCRAFT)))
def test_aircraft_files(case: tuple[dict[str, Any], list[tuple]]) -> None:
    data, paths = case
    try:
        aircraft = parse_aircraft(data, SOURCE)
    except ParameterError as exc:
        assert names_the_field(str(exc), paths), (str(exc), paths)
        event("refused")
        return
    event("accepted")
    assert all_finite(aircraft)
    runs(aircraft=aircraft)


@fuzz_settings(300)
@given(st.one_of(mutated(DECK), rescaled(DECK)))
def test_deck_files(case: tuple[dict[str, Any], list[tuple]]) -> None:
    data, paths = case
    try:
        deck = parse_deck(data, SOURCE)
    except ParameterError as exc:
        assert names_the_field(str(exc), paths), (str(exc), paths)
        event("refused")
        return
    event("accepted")
    assert all_finite(deck)
    runs(deck=deck)


SCENARIOS = {name: packaged("scenarios", name) for name in ("steady-tow", "straighten", "default")}


@fuzz_settings(200)
@given(st.sampled_from(sorted(SCENARIOS)).flatmap(
    lambda name: st.tuples(st.just(name), st.one_of(mutated(SCENARIOS[name]), rescaled(SCENARIOS[name])))))
def test_scenario_files(case: tuple[str, tuple[dict[str, Any], list[tuple]]]) -> None:
    """Loaded and run for 1 s (a controller scenario with the zero controller): the history holds finite
    numbers only, or the run stops with an input error."""
    _, (data, paths) = case
    try:
        scenario = parse_scenario(data, SOURCE, DATA / "scenarios")
    except ParameterError as exc:
        assert names_the_field(str(exc), paths), (str(exc), paths)
        event("refused")
        return
    event("accepted")
    try:
        if scenario.control.type == "controller":
            from heliman_env.sim.simulate import run_controller

            _, rec, _, _ = run_controller(scenario, "zero", duration=1.0)
        else:
            plant = build_plant(scenario)
            _, rec = run_scenario(scenario, source_for(scenario, plant=plant), 1.0, progress=False, plant=plant)
    except HeliManInputError as exc:
        assert SOURCE in str(exc) or "reset option" in str(exc) or "control table" in str(exc), str(exc)
        return
    h = rec.to_arrays()
    assert all(np.isfinite(v).all() for v in h.values())
    assert rec.nonfinite is not None or len(h["t"]) >= 1


CONDITIONS = tomllib.loads((DATA / "conditions.toml").read_text())
SINGLE = ENV_CLASSES["HeliMan/Straighten-v1"][0]


@fuzz_settings(200)
@given(st.one_of(mutated(CONDITIONS), rescaled(CONDITIONS)))
def test_conditions_files(case: tuple[dict[str, Any], list[tuple]]) -> None:
    """Accepted conditions build an env that resets and steps to finite observations and rewards, or the env
    refuses the condition when it is built (its randomisation box against the aircraft and deck)."""
    data, paths = case
    try:
        table = _parse_file(data, SOURCE)
    except ParameterError as exc:
        assert names_the_field(str(exc), paths), (str(exc), paths)
        event("refused")
        return
    event("accepted")
    for condition in table.values():
        try:
            env = SINGLE(disturbance=condition)
        except ParameterError as exc:
            assert "randomisation" in str(exc) or "condition" in str(exc), str(exc)
            continue
        for seed in (0, 1):
            obs, _ = env.reset(seed=seed)
            obs, reward, *_ = env.step(np.array([1.0, 0.5, 0.0, 0.0]))
            assert np.isfinite(obs).all() and math.isfinite(reward)


@fuzz_settings(200)
@given(st.one_of(st.binary(max_size=300), st.text(max_size=300).map(str.encode),
                 st.sampled_from([b"a = [" * 3000, b"\xff\xfe", b"x = 1\nx = 2\n", b"[a]\n[a]\n", b"a = 1e999\n",
                                  b"a = 99999999999999999999\n", b"\x00"])))
def test_the_toml_reader_names_the_file_for_any_bytes(tmp_path_factory: pytest.TempPathFactory, raw: bytes) -> None:
    path = tmp_path_factory.mktemp("raw") / "raw.toml"
    path.write_bytes(raw)
    try:
        data = read_toml_file(path, "test file")
    except ParameterError as exc:
        assert str(path) in str(exc)
        return
    assert isinstance(data, dict)
