"""Property: a training config, however mangled, either resolves into a config whose model arguments are
made, or is refused with ConfigError naming the file; and the files a resumed run reads and extends (the
monitor files, timing.json, eval/evaluations.npz, eval/clock.csv, curriculum.csv), however mangled, either
read back as what train.py writes or are refused with RunFileError naming the file, before training.
Never another exception type."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from agents.algos import model_kwargs
from agents.config import ConfigError, check_env_section, default_config_path, resolve_config
from agents.runs import RunFileError, check_resumable, read_curve, read_run
from heliman_env.model.params import tomllib
from tests.fuzz.strategies import NUMBERS, VALUES, fuzz_settings, mutated

SOURCE = "fuzz.toml"
CONFIGS = {(task, algo): tomllib.loads(default_config_path(task, algo).read_text())
           for task, algo in (("traverse", "ppo"), ("straighten", "ppo"), ("traverse", "sac"), ("stow", "a2c"))}
CONFIGS[("traverse", "ppo-residual")] = tomllib.loads(
    (default_config_path("traverse").parent / "traverse_residual.toml").read_text())


@fuzz_settings(200)
@given(st.sampled_from(sorted(CONFIGS)).flatmap(lambda k: st.tuples(st.just(k), mutated(CONFIGS[k]))))
def test_training_configs(case: tuple[tuple[str, str], tuple[dict[str, Any], list[tuple]]]) -> None:
    (task, algo), (data, _) = case
    algo = algo.split("-")[0]
    try:
        cfg = check_env_section(resolve_config(data, SOURCE, algo), task)
        model_kwargs(cfg, 32)
    except ConfigError as exc:
        assert SOURCE in str(exc) or "n_steps x --n-envs" in str(exc) or "batch_size" in str(exc), str(exc)
        event("refused")
        return
    event("accepted")
    assert cfg["algo"] == algo


TEXT = st.one_of(st.text(max_size=40), st.sampled_from(["", "nan", "inf", "1e999", "9" * 5000, "\x00", "é"]),
                 NUMBERS.map(repr))


@st.composite
def csv_text(draw: st.DrawFn, header: str) -> str:
    """A CSV file that is mostly train.py's (its header, rows of numbers), with cells or lines mangled."""
    lines = [header if draw(st.integers(0, 4)) else draw(TEXT)]
    width = header.count(",") + 1
    for _ in range(draw(st.integers(0, 4))):
        cells = [draw(st.one_of(st.floats(-10, 10).map(repr), st.integers(0, 500).map(str), TEXT))
                 for _ in range(draw(st.sampled_from([width, width, width - 1, width + 1])))]
        lines.append(",".join(cells))
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\r\n"]))


ARRAYS = st.one_of(
    st.integers(0, 3).flatmap(lambda k: st.just(np.arange(k) * 1024)),
    st.tuples(st.integers(0, 3), st.integers(0, 3)).map(lambda s: np.ones(s)),
    st.sampled_from([np.array(["a"]), np.array([np.nan]), np.array([[1 + 2j]]), np.array(True), np.zeros((2, 2, 2)),
                     np.array([[1.0, np.inf]])]),
)


@st.composite
def run_files(draw: st.DrawFn) -> dict[str, Any]:
    """Some of a run folder's files, each either as train.py writes it or mangled."""
    files: dict[str, Any] = {}
    if draw(st.booleans()):
        files["monitor.csv"] = '#{"t_start": 0}\n' + draw(csv_text("r,l,t"))
    if draw(st.booleans()):
        files["timing.json"] = draw(st.one_of(VALUES.map(json.dumps),
                                              st.builds(lambda v: json.dumps({"total_timesteps": v}), VALUES),
                                              st.just("{garbage")))
    if draw(st.booleans()):
        keys = draw(st.lists(st.sampled_from(["timesteps", "results", "ep_lengths", "successes", "other"]),
                             unique=True, max_size=5))
        files["eval/evaluations.npz"] = {k: draw(ARRAYS) for k in keys}
    if draw(st.booleans()):
        files["eval/clock.csv"] = draw(csv_text("timesteps,wall_s,eval_s"))
    if draw(st.booleans()):
        files["curriculum.csv"] = draw(csv_text("timesteps,start_scale,train_success_rate"))
    return files


@fuzz_settings(150)
@given(run_files())
def test_resume_files(tmp_path_factory: pytest.TempPathFactory, files: dict[str, Any]) -> None:
    run = tmp_path_factory.mktemp("run")
    (run / "eval").mkdir()
    (run / "config.json").write_text(json.dumps({"task": "traverse", "seed": 0}))
    for name, content in files.items():
        if isinstance(content, dict):
            np.savez(run / name, **content)
        else:
            (run / name).write_text(content, encoding="utf-8", errors="surrogateescape")
    try:
        check_resumable(run)
    except RunFileError as exc:
        assert any(Path(name).name in str(exc) for name in files), (str(exc), files)
        event("refused")
        return
    event("accepted")
    read_run(run)  # what the sweep summaries read of it, too
    curve = read_curve(run)
    assert curve is None or np.isfinite(curve["timesteps"]).all()
