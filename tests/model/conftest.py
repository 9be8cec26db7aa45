"""Fixtures shared by the plant's tests."""

from __future__ import annotations

import pytest

from tests.model.dynamics_reference import Lagrangian


@pytest.fixture(scope="session")  # built once per worker: deriving it with sympy takes seconds
def lagrangian():
    return Lagrangian()
