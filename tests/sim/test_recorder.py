"""heliman_env/sim/recorder.py: the history is streamed to history.csv as it is recorded, and the plots read
back a bounded number of rows, the first and last included."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from heliman_env.sim.recorder import PLOT_ROWS
from heliman_env.sim.scenario import load_scenario
from heliman_env.sim.simulate import run_scenario
from tests.sim.test_loop import rows


def test_history_is_streamed_to_the_file_not_kept_in_memory(tmp_path: Path) -> None:
    path = tmp_path / "history.csv"
    seen: list[int] = []

    class Peek:  # a hook that counts the file's lines during the run
        def start(self, stepper: object) -> None: ...

        def after_step(self, stepper: object, k: int) -> None:
            if k == 49:
                seen.append(len(path.read_text().splitlines()))

        def end(self, stepper: object) -> None: ...

    _, rec = run_scenario(load_scenario("steady-tow"), duration=30.0, progress=False, history=path,
                          extra_hooks=(Peek(),))
    assert rec.rows == [] and rec.count == 301
    assert seen and seen[0] >= 20, "rows reach the file while the run goes on (51 recorded by then)"
    text = rows(path)
    assert len(text) == 302 and text[0] == rec.columns
    h = rec.to_arrays()
    assert len(h["t"]) == 301 and h["t"][-1] == float(text[-1][0])


def test_plots_read_back_a_bounded_number_of_rows_first_and_last_included(tmp_path: Path) -> None:
    path = tmp_path / "history.csv"
    s = load_scenario("steady-tow")
    _, rec = run_scenario(s, duration=2100.0, progress=False, history=path)
    assert rec.count == 21001 > PLOT_ROWS == 20_000  # the documented bound (docs/simulator.md)
    h = rec.to_arrays()
    text = rows(path)
    assert len(h["t"]) == 20_000
    assert h["t"][0] == float(text[1][0]) and h["x"][-1] == float(text[-1][1])
    assert np.all(np.diff(h["t"]) > 0)
