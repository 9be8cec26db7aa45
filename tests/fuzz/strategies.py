"""Hypothesis strategies and settings shared by the fuzz suite: values a user could put in a file or an
argument (numbers of every kind, strings, booleans, lists, nested tables), and the suite's fixed settings."""

from __future__ import annotations

import copy
import math
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st


def fuzz_settings(max_examples: int) -> settings:
    """Fixed, reproducible settings: a derandomized search (the same examples on every run and machine), no
    example database, no deadline (the machine may be loaded)."""
    return settings(max_examples=max_examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


SPECIAL_FLOATS = st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, math.inf, -math.inf, math.nan, 1e-9,
                                  0.5, 1.0, -1.0, 2.0, 10.0, 100.0, 1e6])
NUMBERS = st.one_of(
    SPECIAL_FLOATS,
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-100.0, max_value=100.0),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.integers(min_value=-5, max_value=5),
)
SCALARS = st.one_of(NUMBERS, st.booleans(), st.text(max_size=12), st.just(""))
VALUES: st.SearchStrategy[Any] = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=8,
)
"""Anything a TOML file can hold (and more: Python ints beyond 64 bits, non-finite floats)."""


def number_like(base: float) -> st.SearchStrategy[Any]:
    """Values around a number a file holds (half of them within a factor of 2 of it, so that many files
    still load and run), scaled far, negated, special, or of another type."""
    near = st.floats(min_value=0.5, max_value=2.0).map(lambda k: base * k if base else k - 1.0)
    return st.one_of(
        near, near, near,
        st.sampled_from([base * k for k in (0.0, -1.0, 10.0, 1e3, 1e-3, 1e9)]),
        NUMBERS,
        VALUES,
    )


def leaf_paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path to a leaf (and to every table and list) of a parsed TOML document."""
    out = [prefix] if prefix else []
    if isinstance(data, dict):
        for k, v in data.items():
            out += leaf_paths(v, (*prefix, k))
    elif isinstance(data, list) and data and isinstance(data[0], dict):
        for i, v in enumerate(data):
            out += leaf_paths(v, (*prefix, i))
    return out


def get(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


@st.composite
def mutated(draw: st.DrawFn, base: dict[str, Any]) -> tuple[dict[str, Any], list[tuple]]:
    """The document with 1-3 mutations: a value replaced (by one near it or by anything), a key removed,
    an unknown key added. Returns it and the mutated paths."""
    data = copy.deepcopy(base)
    touched = []
    for _ in range(draw(st.integers(1, 3))):
        paths = leaf_paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = get(data, path[:-1])
        key = path[-1]
        op = draw(st.sampled_from(["replace", "replace", "replace", "element", "remove", "add"]))
        old = parent[key]
        if op == "element" and isinstance(old, list) and old and not isinstance(old[0], dict):
            i = draw(st.integers(0, len(old) - 1))
            old[i] = draw(number_like(float(old[i])) if isinstance(old[i], (int, float)) else VALUES)
        elif op == "remove" and isinstance(parent, dict):
            del parent[key]
        elif op == "add" and isinstance(old, dict):
            old[draw(st.sampled_from(["colour", "speed", "x", "name2"]))] = draw(VALUES)
        else:
            is_number = isinstance(old, (int, float)) and not isinstance(old, bool)
            parent[key] = draw(number_like(float(old)) if is_number else VALUES)
        touched.append(path)
    return data, touched
