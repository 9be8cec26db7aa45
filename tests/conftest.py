"""Shared set-up and fixtures of the test suite: headless graphics, the repository root on sys.path (for
train.py and benchmarks/), the default aircraft and deck, and one local Ray instance of 2 CPUs for the tests marked
`ray` (all in one xdist group, so one worker starts it once)."""

from __future__ import annotations

import os
import sys

import pytest

from tests import ROOT

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session")
def aircraft():
    from heliman_env.model import load_aircraft

    return load_aircraft()


@pytest.fixture(scope="session")
def deck():
    from heliman_env.model import load_deck

    return load_deck()


@pytest.fixture(scope="session")
def ray_local():
    """A local Ray instance with 2 CPUs, shared by the session's Ray tests (skipped without Ray)."""
    ray = pytest.importorskip("ray", reason="Ray is not installed (extra [ray])")
    started = not ray.is_initialized()
    if started:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, object_store_memory=200 * 1024**2)
    yield ray
    if started:
        ray.shutdown()
