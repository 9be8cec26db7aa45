"""Property: a campaign file, however mangled (values replaced by anything, keys removed or added, runs and
options of every kind), either loads into runs whose suites and controllers are checked (check_jobs), or is
refused with the project's input error naming the file or the campaign; and a campaign record
(campaign.json) under --resume either reads or is refused naming it. Never another exception type."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from heliman_env.bench.campaign import CAMPAIGN_FILE, check_jobs, load_campaign, read_campaign
from heliman_env.errors import HeliManInputError
from heliman_env.model.params import tomllib
from tests.fuzz.strategies import VALUES, fuzz_settings, mutated

CAMPAIGN = tomllib.loads('''
version = "v2"
episodes = 2
batch_size = 2
plots = false
controllers = ["zero", "pid"]
tasks = ["traverse"]
suites = ["calm", "windy"]
[options.pid]
config = "pid"
[[run]]
controller = "random"
task = "stow"
suite = "sea_state"
episodes = 1
options = {seed = 3, hold = 5}
''')


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if v == v and abs(v) != float("inf") else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(str(k))} = {toml_value(x)}" for k, x in v.items()) + "}"


def toml_text(data: dict[str, Any]) -> str:
    """The document as TOML, every table inline (so any mangled structure can be written)."""
    return "".join(f"{json.dumps(str(k))} = {toml_value(v)}\n" for k, v in data.items())


@fuzz_settings(100)
@given(mutated(CAMPAIGN))
def test_campaign_files(tmp_path_factory: pytest.TempPathFactory, case: tuple[dict[str, Any], list[tuple]]) -> None:
    data, _ = case
    path = tmp_path_factory.mktemp("c") / "campaign.toml"
    path.write_text(toml_text(data))
    try:
        jobs, settings = load_campaign(path)
        check_jobs(jobs)
    except HeliManInputError as exc:
        assert str(path) in str(exc) or "campaign" in str(exc) or "controller" in str(exc) or "suite" in str(exc) \
            or "episodes" in str(exc), str(exc)
        event("refused")
        return
    event("accepted")
    assert jobs and all(j.batches() for j in jobs) and isinstance(settings["plots"], bool)


RECORD = {"source": "c.toml", "heliman_version": "x", "executor": "serial", "wall_s": 1.5,
          "jobs": [{"name": "zero-traverse-calm", "controller": "zero", "done": True,
                    "result": {"episodes": 2, "success_rate": 0.5, "failures": {"timeout": 1}}}]}


@fuzz_settings(100)
@given(st.one_of(mutated(RECORD), VALUES.map(lambda v: (v, []))))
def test_campaign_records(tmp_path_factory: pytest.TempPathFactory, case: tuple[Any, list[tuple]]) -> None:
    record, _ = case
    folder: Path = tmp_path_factory.mktemp("record")
    try:
        text = json.dumps(record)
    except (ValueError, TypeError):  # a value JSON cannot hold (a non-finite float is written as NaN, fine)
        return
    (folder / CAMPAIGN_FILE).write_text(text)
    try:
        read = read_campaign(folder)
    except HeliManInputError as exc:
        assert CAMPAIGN_FILE in str(exc), str(exc)
        event("refused")
        return
    event("accepted")
    assert all(isinstance(j["name"], str) for j in read["jobs"])
