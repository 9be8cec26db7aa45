"""agents/runs.py: train.py run folders read as checked data (the sweep summaries and --resume read them):
a file that is not what train.py writes is an error naming it and the entry, never a traceback, and nothing
is unpickled."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from agents.runs import RunFileError, check_resumable, read_evaluations, read_monitor, read_run
from agents.sweep import main as sweep_main


def run_folder(tmp_path: Path) -> Path:
    run = tmp_path / "run"
    (run / "eval").mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"task": "traverse", "seed": 0}))
    np.savez(run / "eval" / "evaluations.npz", timesteps=np.array([10, 20]), results=np.ones((2, 3)),
             ep_lengths=np.ones((2, 3)), successes=np.zeros((2, 3)))
    (run / "monitor.csv").write_text('#{"t_start": 0}\nr,l,t\n1.5,10,0.1\n-2,12,0.2\n')
    return run


def test_a_run_folder_of_train_py_reads(tmp_path: Path) -> None:
    run = run_folder(tmp_path)
    check_resumable(run)
    assert read_monitor(run / "monitor.csv") == [(1.5, 10.0), (-2.0, 12.0)]
    assert read_run(run)["last_eval_success_rate"] == 0.0


@pytest.mark.parametrize(("arrays", "message"), [
    ({"timesteps": np.array([1]), "results": np.array([[{"a": 1}]], dtype=object), "ep_lengths": np.ones((1, 1))},
     "Object arrays cannot be loaded"),
    ({"timesteps": np.array([1, 2]), "results": np.ones((3, 2)), "ep_lengths": np.ones((3, 2))}, "expected (K,)"),
    ({"timesteps": np.array([1]), "results": np.array([[np.nan]]), "ep_lengths": np.ones((1, 1))},
     "expected finite numbers"),
    ({"timesteps": np.array(["a"]), "results": np.ones((1, 1)), "ep_lengths": np.ones((1, 1))},
     "timesteps is <U1"),
    ({"results": np.ones((1, 1))}, "no 'timesteps' array"),
], ids=["object", "shapes", "nan", "text", "missing"])  # fmt: skip
def test_an_evaluation_history_that_is_not_train_pys_is_refused(tmp_path: Path, arrays: dict,
                                                                message: str) -> None:
    path = tmp_path / "evaluations.npz"
    np.savez(path, **arrays)
    with pytest.raises(RunFileError, match=re.escape(message)) as err:
        read_evaluations(path)
    assert str(path) in str(err.value)


def test_sweep_summarize_over_an_object_array_is_one_line(tmp_path: Path, capsys) -> None:
    run = run_folder(tmp_path)
    np.savez(run / "eval" / "evaluations.npz", timesteps=np.array([1]), ep_lengths=np.ones((1, 1)),
             results=np.array([[{"a": 1}]], dtype=object))
    assert sweep_main(["summarize", str(run), "--out", str(tmp_path / "summary")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("agents.sweep summarize: error: ") and "evaluations.npz" in err and err.count("\n") == 1
    assert not (tmp_path / "summary").exists()


@pytest.mark.parametrize(("name", "text", "message"), [
    ("config.json", '{"task": "traverse", "seed": "zero"}', "expected a name and an integer"),
    ("config.json", "[1]", "expected a JSON object"),
    ("timing.json", '{"total_timesteps": -5}', "total_timesteps = -5"),
    ("evaluation/summary.json", '{"success_rate": "all"}', "success_rate = 'all'"),
])  # fmt: skip
def test_a_garbage_run_file_is_one_line_in_a_summary(tmp_path: Path, capsys, name: str, text: str,
                                                     message: str) -> None:
    run = run_folder(tmp_path)
    (run / name).parent.mkdir(exist_ok=True)
    (run / name).write_text(text)
    assert sweep_main(["summarize", str(run), "--out", str(tmp_path / "summary")]) == 2
    err = capsys.readouterr().err
    assert message in err and name.split("/")[-1] in err and err.count("\n") == 1, err
