"""heliman_env/bench/suite.py: suite files checked, every size they set bounded (the scenarios a run keeps,
the seeds they make)."""

from __future__ import annotations

from pathlib import Path

import pytest

import heliman_env  # noqa: F401 (registers the envs)
from heliman_env.bench.suite import MAX_EPISODES, load_suite, read_suite_file
from heliman_env.model import ParameterError


@pytest.mark.parametrize(("text", "expected"), [
    ('version = "x"\nepisodes = 1000000000\ntask_version = 1\n[conditions.calm]\nseed_offset = 0\n',
     f"episodes = 1000000000 is invalid: an integer from 1 to {MAX_EPISODES}"),
    ('version = "x"\ntask_version = 1\n[conditions.calm]\nseed_offset = 1' + "0" * 400 + "\n",
     "seed_offset, an integer from 0 to 2147483648"),
])  # fmt: skip
def test_a_suite_file_cannot_ask_for_unbounded_scenarios_or_seeds(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "suite.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        read_suite_file(path)
    assert str(path) in str(info.value) and expected in str(info.value)


def test_the_shipped_suites_are_within_the_bounds() -> None:
    assert load_suite("traverse", "windy").episodes == 100 <= MAX_EPISODES


@pytest.mark.parametrize(("text", "expected"), [
    ('version = "x"\nepisodes = 2.5\ntask_version = 1\n[conditions.calm]\nseed_offset = 0\n', "episodes = 2.5"),
    ('version = "x"\ntask_version = 1\n[conditions.calm]\nseed_offset = 1.5\n', "seed_offset, an integer"),
    ('version = "x"\ntask_version = 1\nseeds = 3\n[conditions.calm]\nseed_offset = 0\n', "unknown key 'seeds'"),
    ('version = "x"\ntask_version = 1\n', "[conditions] must hold"),
    ('version = 2\n[conditions.calm]\nseed_offset = 0\n', "version = 2 is invalid"),
])
def test_suite_files_are_checked(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "suite.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        read_suite_file(path)
    assert str(path) in str(info.value) and expected in str(info.value)


def test_suite_file_and_seed_scheme():
    s = load_suite("traverse", "calm")
    assert s.version == "v4" and s.episodes == 100 and s.env_id == "HeliMan/Traverse-v2"
    assert s.seeds(3) == [s.base_seed, s.base_seed + 1, s.base_seed + 2]
    sea = load_suite("straighten", "sea_state")
    assert sea.env_kwargs() == {"disturbance": "ship_sea_state"}
    assert load_suite("straighten", "sea_state", version="v2").env_kwargs() == {"disturbance": "sea_state"}
    # the v1 seeds: the task's suite seed plus the condition's offset
    bases = {(t, c): load_suite(t, c).base_seed for t in ("straighten", "traverse", "stow")
             for c in ("calm", "windy", "sea_state")}
    assert bases[("straighten", "calm")] == 1_110_000 and bases[("traverse", "windy")] == 1_220_000
    assert bases[("stow", "sea_state")] == 1_330_000 and len(set(bases.values())) == 9
    with pytest.raises(ValueError, match="does not register"):
        load_suite("traverse", "calm", version="v1")  # the v0 tasks are gone
    with pytest.raises(ValueError, match="allowed"):
        load_suite("traverse", "hurricane")
    with pytest.raises(ValueError, match="only 100"):
        s.seeds(101)
    with pytest.raises(ValueError, match="not found"):
        load_suite("traverse", "calm", version="v99")
