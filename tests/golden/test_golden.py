"""Golden outputs (tests/golden/outputs.py): every shipped scenario's history.csv and the PID baseline's
calm-suite episodes.csv are byte-identical to the recorded ones on the machine kind that recorded them,
and agree column sum by column sum to 1e-6 elsewhere."""

from __future__ import annotations

import math

import pytest

from tests.golden.outputs import cpu_fingerprint, load, produce


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    return produce(tmp_path_factory.mktemp("golden"))


def test_golden_outputs_are_unchanged(outputs, capsys):
    golden = load()
    expected = golden["outputs"]
    assert set(outputs) == set(expected), "the set of golden files changed: record them with --update"
    same_cpu = golden["cpu"] == cpu_fingerprint()
    problems = []
    for key, got in outputs.items():
        want = expected[key]
        if same_cpu:
            if got["sha256"] != want["sha256"]:
                problems.append(f"{key}: sha256 differs")
            continue
        for col, value in want["column_sums"].items():
            other = got["column_sums"].get(col, math.nan)
            if not math.isclose(other, value, rel_tol=1e-6, abs_tol=1e-9):
                problems.append(f"{key}: column {col} sums to {other!r}, golden {value!r}")
    capsys.readouterr()
    assert not problems, "\n".join(problems)


def test_released_task_versions_declare_what_they_did():
    """Observation, reward, costs and failures of every registered version are the recorded ones: a change
    is a new task version (tests/golden/task_terms.py)."""
    import json

    from tests.golden.task_terms import RECORD, declarations

    recorded = json.loads(RECORD.read_text())
    now = json.loads(json.dumps(declarations()))
    missing = sorted(set(now) - set(recorded))
    assert not missing, f"record the new versions with python -m tests.golden.task_terms --update: {missing}"
    changed = sorted(k for k in now if now[k] != recorded[k])
    assert not changed, f"released task versions changed their declarations (make a new version): {changed}"
