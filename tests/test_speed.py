"""Smoke test of `heliman speed --quick`: it runs end to end and writes every figure (no timing limits)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from heliman_env.cli import main


def _positive_finite(value: object) -> bool:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return number and math.isfinite(value) and value > 0


@pytest.mark.slow
def test_speed_quick_writes_every_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "s.json"
    assert main(["speed", "--quick", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    for heading in ("1-2.", "3.", "4.", "5.", "7. Integrators side by side"):
        assert heading in printed

    fig = json.loads(out.read_text())
    assert fig["quick"] is True
    assert _positive_finite(fig["dt_s"]) and _positive_finite(fig["n_substeps"])

    rows = fig["step"]
    assert [r["n"] for r in rows] == sorted(r["n"] for r in rows) and 256 in [r["n"] for r in rows]
    for row in rows:
        for key in ("n", "serial_us", "parallel_us", "speedup", "sim_s_per_wall_s_per_core"):
            assert _positive_finite(row[key]), (key, row)

    expected = {
        "interpreted": ("n", "steps", "us_per_step", "compiled_us_per_step", "ratio"),
        "startup": ("uncached_import_s", "uncached_first_step_s", "cached_import_s", "cached_first_step_s"),
        "memory": ("n", "baseline_mb", "peak_mb", "delta_mb", "arrays_mb"),
    }
    for section, keys in expected.items():
        for key in keys:
            assert _positive_finite(fig[section][key]), (section, key, fig[section])
    assert fig["memory"]["n"] == 4096
    integrators = fig["integrators"]
    assert [(r["workload"], r["n"]) for r in integrators["rows"]] == [
        ("tow", 1), ("tow", 256), ("random commands", 1), ("random commands", 256)]
    for row in integrators["rows"]:
        for key in ("rk4_us_per_sim_s", "adaptive_us_per_sim_s", "ratio", "adaptive_evaluations_per_sim_s"):
            assert _positive_finite(row[key]), (key, row)
        assert row["ratio"] == pytest.approx(row["adaptive_us_per_sim_s"] / row["rk4_us_per_sim_s"])
        assert (row["rk4_dt_s"], row["rk4_evaluations_per_sim_s"]) == (0.01, 400.0)
    # start-up: the first step comes after the import in the same process
    for label in ("uncached", "cached"):
        assert fig["startup"][f"{label}_first_step_s"] > fig["startup"][f"{label}_import_s"]


def test_speed_integrators_alone_writes_the_side_by_side_figure(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "i.json"
    assert main(["speed", "--integrators", "--quick", "--json", str(out)]) == 0
    assert "7. Integrators side by side" in capsys.readouterr().out
    fig = json.loads(out.read_text())
    assert set(fig) == {"quick", "environment", "integrators"}
    assert all(_positive_finite(r["ratio"]) for r in fig["integrators"]["rows"])
