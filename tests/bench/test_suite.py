"""heliman_env/bench/suite.py: suite files checked, every size they set bounded (the scenarios a run keeps,
the seeds they make)."""

from __future__ import annotations

from pathlib import Path

import pytest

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
