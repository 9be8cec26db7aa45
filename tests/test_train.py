"""train.py: a smoke run writes its folder, resumes from its checkpoint, loads into the harness, and a
fixed seed gives the same evaluation numbers twice; bad options give clear errors."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from tests import ROOT

sys.path.insert(0, str(ROOT))


import train
from tests.payloads import pickled_payload, pickled_run_folder, sb3_zip_payload

SMOKE_CONFIG = """
[ppo]
n_steps = 256
batch_size = 256
n_epochs = 2
net_arch = [32, 32]
[eval]
freq = 1024
episodes = 2
[checkpoint]
freq = 1024
"""


@pytest.fixture(scope="module")
def config(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cfg") / "smoke.toml"
    path.write_text(SMOKE_CONFIG)
    return path


def smoke(out: Path, config: Path, *extra: str, steps: int = 2048) -> int:
    return train.main(["--task", "traverse", "--total-timesteps", str(steps), "--n-envs", "4", "--seed", "3",
                       "--out", str(out), "--config", str(config), "--eval-episodes", "2", *extra])


@pytest.fixture(scope="module")
def run(tmp_path_factory, config) -> Path:
    out = tmp_path_factory.mktemp("runs") / "smoke"
    assert smoke(out, config) == 0
    return out


def test_smoke_run_writes_the_run_folder(run: Path) -> None:
    for name in ("config.json", "policy.pt", "normalization.npz", "manifest.json", "learning_curve.csv",
                 "learning_curve.png", "timing.json", "monitor.csv", "eval/evaluations.npz", "eval/best/policy.pt",
                 "evaluation/summary.json", "evaluation/episodes.csv"):
        assert (run / name).is_file(), name
    assert not list(run.rglob("*.pkl")) and not list(run.rglob("*.zip"))  # no pickles anywhere
    cfg = json.loads((run / "config.json").read_text())
    assert cfg["task"] == "traverse" and cfg["n_envs"] == 4 and cfg["ppo"]["n_steps"] == 256
    timing = json.loads((run / "timing.json").read_text())
    assert timing["total_timesteps"] == 2048
    assert 0 < timing["env_s"] < timing["wall_s"] and 0 < timing["eval_s"] < timing["wall_s"]
    assert timing["env_s"] + timing["eval_s"] + timing["learner_s"] == pytest.approx(timing["wall_s"])
    summary = json.loads((run / "evaluation" / "summary.json").read_text())
    assert summary["episodes"] == 2 and summary["task"] == "traverse"
    # eval/clock.csv: one row per evaluation (every 1024 steps), wall and eval seconds growing.
    clock = np.loadtxt(run / "eval" / "clock.csv", delimiter=",", skiprows=1, ndmin=2)
    assert clock[:, 0].tolist() == [1024, 2048]
    assert np.all(np.diff(clock[:, 1]) > 0) and np.all(np.diff(clock[:, 2]) > 0)
    assert np.all(clock[:, 2] < clock[:, 1]) and clock[-1, 2] == pytest.approx(timing["eval_s"], rel=1e-6)
    # Checkpoints every 1024 steps, each with its optimizer state and normalisation statistics.
    assert {p.name for p in (run / "checkpoints").iterdir()} >= {"step_000000001024", "step_000000002048"}
    assert {p.name for p in (run / "checkpoints" / "step_000000002048").iterdir()} == {
        "policy.pt", "optimizer.pt", "normalization.npz", "manifest.json"}


def test_resume_continues_from_the_last_checkpoint(run: Path, config: Path) -> None:
    assert smoke(run, config, "--resume", "--no-final-eval", steps=3072) == 0
    timing = json.loads((run / "timing.json").read_text())
    assert timing["resumed_from"] == 2048 and timing["total_timesteps"] == 3072
    assert timing["previous_segments"]["total_timesteps"] == 2048
    assert (run / "checkpoints" / "step_000000003072" / "manifest.json").is_file()
    assert (run / "resume1.monitor.csv").is_file()
    # The evaluations of the first segment are kept in front of the resumed ones.
    steps = np.load(run / "eval" / "evaluations.npz")["timesteps"]
    assert list(steps) == [1024, 2048, 3072]
    # So are their wall-clock rows (clock.csv: timesteps, wall s and eval s so far), and the resumed
    # segment's clock goes on from the checkpoint's row: the time to a success rate spans the segments.
    clock = np.loadtxt(run / "eval" / "clock.csv", delimiter=",", skiprows=1)
    assert list(clock[:, 0]) == [1024, 2048, 3072]
    assert np.all(np.diff(clock[:, 1]) > 0) and np.all(np.diff(clock[:, 2]) > 0) and (clock[:, 2] > 0).all()
    assert clock[2, 2] - clock[1, 2] == pytest.approx(timing["eval_s"], rel=1e-6)  # this segment's evaluations


def test_policy_loads_into_the_harness(run: Path) -> None:
    from agents import load_policy
    from heliman_env.bench.runner import run_bench

    policy = load_policy(run)
    result = run_bench(policy, "traverse", "calm", episodes=2, record_traces=False)
    assert result.summary["episodes"] == 2
    obs = np.zeros((3, 37), dtype=np.float32)  # the v2 observation
    actions = policy(obs, {})
    assert actions.shape == (3, 4) and np.all(np.abs(actions) <= 1.0)
    # By name through the harness, as `heliman bench --controller ppo:RUN` does.
    named = run_bench(f"ppo:{run}", "traverse", "calm", episodes=2, record_traces=False)
    assert named.summary["success_rate"] == result.summary["success_rate"]


def test_fixed_seed_gives_the_same_evaluation_twice(tmp_path: Path, config: Path) -> None:
    summaries = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert smoke(out, config, steps=1024) == 0
        summaries.append(json.loads((out / "evaluation" / "summary.json").read_text()))
    keys = ("success_rate", "mean_time_s", "peak_probe_force_kN", "peak_side_force_ratio", "cost")
    for k in keys:
        assert summaries[0][k] == summaries[1][k], k
    a = np.load(tmp_path / "a" / "eval" / "evaluations.npz")["results"]
    b = np.load(tmp_path / "b" / "eval" / "evaluations.npz")["results"]
    assert np.array_equal(a, b)


def test_existing_run_is_not_overwritten_without_force(run: Path, config: Path, capsys) -> None:
    before = (run / "policy.pt").stat().st_mtime_ns
    assert smoke(run, config, steps=256) == 2
    assert "exists and is not empty" in capsys.readouterr().err
    assert (run / "policy.pt").stat().st_mtime_ns == before


def test_a_run_folder_being_written_by_another_run_is_refused(tmp_path: Path, config: Path, capsys) -> None:
    from heliman_env.io import ClaimedFolder

    out = tmp_path / "busy"
    with ClaimedFolder(out):  # another live run holds the folder (the same lock a second train.py takes)
        for extra in ((), ("--force",), ("--resume",)):
            assert smoke(out, config, *extra, steps=256) == 2
            assert "is being written by another run" in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())  # nothing was written into it


def test_resume_skips_a_damaged_newest_checkpoint_and_refuses_one_without_normalization(
        tmp_path: Path, config: Path, capsys) -> None:
    out = tmp_path / "r"
    assert smoke(out, config, "--no-final-eval", steps=2048) == 0
    newest = out / "checkpoints" / "step_000000002048"
    (newest / "policy.pt").write_bytes(b"not a weights file")  # damaged: its hash no longer matches
    assert smoke(out, config, "--resume", "--no-final-eval", steps=2560) == 0
    text = capsys.readouterr().out
    assert "skipping checkpoint step_000000002048" in text and "damaged" in text
    assert json.loads((out / "timing.json").read_text())["resumed_from"] == 1024
    for d in (out / "checkpoints").iterdir():
        (d / "normalization.npz").unlink()
    assert smoke(out, config, "--resume", "--no-final-eval", steps=4096) == 2
    captured = capsys.readouterr()
    assert "normalization.npz" in captured.out and "no valid checkpoint" in captured.err


def test_a_pickled_run_folder_is_refused_with_the_conversion_hint(tmp_path: Path) -> None:
    from agents import load_policy
    from agents.checkpoint import PolicyFileError

    folder = tmp_path / "old"
    folder.mkdir()
    (folder / "model.zip").write_bytes(b"PK")  # never opened
    (folder / "vecnormalize.pkl").write_bytes(b"\x80\x04")
    with pytest.raises(PolicyFileError, match=r"pickles.*--trust-pickle"):
        load_policy(folder)


@pytest.mark.parametrize(("args", "message"), [
    (["--task", "fly"], "invalid choice"),
    (["--task", "traverse", "--total-timesteps", "0", "--out", "x"], "--total-timesteps"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--seed", "500"], "--seed"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--n-envs", "0"], "--n-envs"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--resume", "--force"], "exclude"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--torch-threads", "0"], "--torch-threads"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--torch-threads", "1000000"],
     "--torch-threads 1000000: allowed 1 to 256"),
    (["--task", "traverse", "--total-timesteps", str(10**13), "--out", "x"], "at most 1000000000000"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--plant-threads", "0"], "--plant-threads 0"),
    (["--task", "traverse", "--total-timesteps", "10", "--out", "x", "--plant-threads", "999"], "allowed 1 to"),
])  # fmt: skip
def test_bad_options_give_clear_errors(args: list[str], message: str, capsys) -> None:
    with pytest.raises(SystemExit):
        train.parse_args(args)
    assert message in capsys.readouterr().err


def test_bad_config_and_resume_without_checkpoint(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[ppo]\nlearning_rate = -1\n")
    assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "r"),
                       "--config", str(bad)]) == 2
    assert "ppo.learning_rate = -1" in capsys.readouterr().err
    bad.write_text("[ppo]\nlearning_rat = 0.1\n")
    assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "r"),
                       "--config", str(bad)]) == 2
    assert "unknown key ppo.learning_rat" in capsys.readouterr().err
    for text, message in (("a = " + "[" * 50_000 + "]" * 50_000 + "\n", "nested too deeply"),
                          (b"x = '\xff'\n", "not UTF-8")):  # read like the parameter files: one line, the file named
        bad.write_bytes(text if isinstance(text, bytes) else text.encode())
        assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "r"),
                           "--config", str(bad)]) == 2
        err = capsys.readouterr().err
        assert f"{bad}" in err and message in err and err.count("\n") == 1, err
    assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "empty"),
                       "--resume"]) == 2
    assert "no valid checkpoint" in capsys.readouterr().err


def test_out_a_file_the_current_folder_or_a_garbage_run_config_are_errors(
        tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    """`--out FILE`, `--out .` (with --force it would have removed the current folder) and a
    config.json that is not JSON end in one line and exit 2, before anything is built."""
    base = ["--task", "traverse", "--total-timesteps", "10"]
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert train.main([*base, "--out", str(blocker)]) == 2
    assert "is a file, not a run folder" in capsys.readouterr().err
    assert train.main([*base, "--out", str(blocker / "run")]) == 2
    assert "cannot create the run folder" in capsys.readouterr().err
    monkeypatch.chdir(tmp_path)
    assert train.main([*base, "--out", ".", "--force"]) == 2
    assert "the current folder" in capsys.readouterr().err and blocker.is_file()
    run = tmp_path / "r"
    run.mkdir()
    (run / "config.json").write_bytes(b"{garbage\xff")
    assert train.main([*base, "--out", str(run), "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "config.json" in err and "not valid JSON" in err


def test_resume_with_a_config_of_another_architecture_is_an_error(run: Path, tmp_path: Path, capsys) -> None:
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(run, out)
    other = tmp_path / "wide.toml"
    other.write_text(SMOKE_CONFIG.replace("net_arch = [32, 32]", "net_arch = [48, 48]"))
    assert smoke(out, other, "--resume", "--no-final-eval", steps=4096) == 2
    err = capsys.readouterr().err
    assert err.startswith("train.py: error: --resume: ") and "policy.pt: does not fit" in err and err.count("\n") == 1


@pytest.mark.parametrize("out", ["loop", "n" * 300])
def test_an_out_that_cannot_be_a_folder_is_one_line(tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch,
                                                    out: str) -> None:
    """A loop of symbolic links or a name too long for the filesystem: one line naming --out, a single run
    and a sweep alike, before anything is built."""
    monkeypatch.chdir(tmp_path)
    Path("loop").symlink_to("loop2")
    Path("loop2").symlink_to("loop")
    base = ["--task", "traverse", "--total-timesteps", "10", "--out", out]
    for extra in ([], ["--resume"], ["--seeds", "0"]):
        assert train.main([*base, *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith("train.py: error: --out ") and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop", "loop2"]


@pytest.mark.parametrize(("extra", "files", "where"), [
    (["--config", "{dir}/c.toml"], {"c.toml": "[ppo]\nn_steps = " + "9" * 5000 + "\n"}, "c.toml"),
    (["--seeds", "0", "--grid", "{dir}/g.toml"], {"g.toml": '[grid]\n"ppo.n_steps" = [' + "9" * 5000 + "]\n"},
     "g.toml"),
    (["--seeds", "0", "--grid", "ppo.n_steps=" + "9" * 5000], {}, "--grid ppo.n_steps"),
], ids=["config", "grid-file", "grid-value"])  # fmt: skip
def test_an_integer_too_long_to_read_is_one_line(tmp_path: Path, capsys, extra: list[str], files: dict[str, str],
                                                 where: str) -> None:
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    argv = ["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "out"),
            *(a.format(dir=tmp_path) for a in extra)]
    assert train.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("train.py: error: ") and err.count("\n") == 1, err
    assert where in err and "an integer of more than 4300 digits" in err
    assert not (tmp_path / "out").exists()


def _manifests(folder: Path, change) -> None:
    for manifest in (folder / "checkpoints").glob("step_*/manifest.json"):
        data = json.loads(manifest.read_text())
        change(data)
        manifest.write_text(json.dumps(data))


@pytest.mark.parametrize(("damage", "message"), [
    (lambda f: _manifests(f, lambda m: m.pop("num_timesteps")), "no valid checkpoint"),
    (lambda f: _manifests(f, lambda m: m.update(num_timesteps="abc")), "no valid checkpoint"),
    (lambda f: (f / "eval" / "evaluations.npz").write_bytes(b"garbage"), "evaluations.npz: not a readable"),
    (lambda f: np.savez(f / "eval" / "evaluations.npz", timesteps=np.array([1]), ep_lengths=np.ones((1, 1)),
                        results=np.array([[{"a": 1}]], dtype=object)), "Object arrays cannot be loaded"),
    (lambda f: (f / "timing.json").write_text("{garbage"), "timing.json: not valid JSON"),
    (lambda f: (f / "timing.json").write_text('{"total_timesteps": "many"}'), "total_timesteps = 'many'"),
    (lambda f: (f / "monitor.csv").write_text("#{}\nr,l,t\nabc,def,1\n"), "monitor.csv: episode row 2"),
    (lambda f: (f / "eval" / "clock.csv").write_text("a,b\n1,2\n"), "clock.csv: expected the header"),
    (lambda f: (f / "curriculum.csv").write_text("timesteps,start_scale,train_success_rate\n0,7,0\n"),
     "start_scale = 7.0"),
], ids=["no-steps", "steps-text", "evaluations", "object-array", "timing", "timing-steps", "monitor", "clock",
        "curriculum"])  # fmt: skip
def test_resume_reads_every_file_it_extends_before_training(run: Path, config: Path, tmp_path: Path, capsys,
                                                            damage, message: str) -> None:
    """A damaged file of the run folder is one line and exit 2 before anything is built or trained (a
    traceback, some only after training had finished, before)."""
    import shutil
    import time

    out = tmp_path / "copy"
    shutil.copytree(run, out)
    damage(out)
    before = sorted(p.name for p in (out / "checkpoints").iterdir())
    t0 = time.perf_counter()
    assert smoke(out, config, "--resume", "--no-final-eval", steps=8192) == 2
    err = capsys.readouterr().err
    assert err.startswith("train.py: error: --resume: ") and message in err and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 30
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == before  # nothing trained


@pytest.mark.parametrize(("config_text", "extra", "message"), [
    ("[ppo]\nnet_arch = [1000000000, 1000000000]\n", [], "ppo.net_arch = [1000000000, 1000000000]: a list of 1"),
    ("[ppo]\nnet_arch = [64, 64, 64, 64, 64, 64, 64, 64, 64]\n", [], "a list of 1 to 8 layer widths"),
    ("[ppo]\nn_steps = 10000000\n", [], "ppo.n_steps = 10000000: at most"),
    ("[ppo]\nn_steps = 65536\nbatch_size = 64\n", ["--n-envs", "32"], "the rollout holds at most 1048576"),
    ("[eval]\nepisodes = 100000\n", [], "eval.episodes = 100000: at most 1000"),
    ("[ppo]\nlearning_rate = " + "1" * 400 + "\n", [], "ppo.learning_rate = 111"),
    ("[env]\ncontrol_period = 3600.0\n", [], "env.control_period = 3600.0: must be shorter than the traverse"),
    ("[env]\ncontrol_period = 0.123\n", [], "a whole multiple of the physics step 0.01 s"),
    ("[env]\ndisturbance = \"stormy\"\n", [], "env.disturbance='stormy': allowed"),
])  # fmt: skip
def test_every_size_a_config_sets_is_bounded(tmp_path: Path, capsys, config_text: str, extra: list[str],
                                             message: str) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text(config_text)
    out = tmp_path / "out"
    assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(out), "--config", str(cfg),
                       *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("train.py: error: ") and message in err and err.count("\n") == 1, err
    assert not out.exists()


@pytest.mark.parametrize(("seeds", "message"), [
    ("0-100000000", "seeds from 0 to 99"), ("5-2", "low <= high"), ("-1", "expected integers"),
])
def test_a_seed_range_is_checked_before_it_is_expanded(tmp_path: Path, capsys, seeds: str, message: str) -> None:
    import time

    t0 = time.perf_counter()
    assert train.main(["--task", "traverse", "--total-timesteps", "10", "--out", str(tmp_path / "s"),
                       "--seeds", seeds]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 10 and not (tmp_path / "s").exists()


def test_resume_never_unpickles_a_checkpoint(tmp_path: Path, capsys) -> None:
    """`train.py --resume` on a run whose checkpoints are pickles (SB3's CheckpointCallback files, or a
    checkpoint folder holding model.zip and vecnormalize.pkl): each is skipped, unopened, with the reason, and
    the command stops with exit 2 before building anything."""
    pytest.importorskip("torch")
    import train

    marker = tmp_path / "ran"
    out = tmp_path / "run"
    checkpoints = out / "checkpoints"
    pickled_run_folder(checkpoints / "step_000000002048", marker)
    (checkpoints / "rl_model_4096_steps.zip").write_bytes(sb3_zip_payload(marker))
    (checkpoints / "rl_model_vecnormalize_4096_steps.pkl").write_bytes(pickled_payload(marker))
    assert train.main(["--task", "traverse", "--total-timesteps", "8192", "--out", str(out), "--resume"]) == 2
    captured = capsys.readouterr()
    assert "skipping checkpoint step_000000002048" in captured.out and "--trust-pickle" in captured.out
    assert "no valid checkpoint" in captured.err
    assert not marker.exists()


def _shipped_configs() -> list[tuple[str, str, Path]]:
    """(task, algo, path) of every config under agents/configs (PPO's at the top, ALGO/TASK.toml below)."""
    from heliman_env.envs.registry import task_names

    out = []
    for path in sorted((ROOT / "agents" / "configs").rglob("*.toml")):
        algo = path.parent.name if path.parent.name != "configs" else "ppo"
        task = next(t for t in task_names() if path.stem == t or path.stem.startswith(f"{t}_"))
        out.append((task, algo, path))
    return out


@pytest.mark.parametrize(("task", "algo", "path"), _shipped_configs(),
                         ids=[str(p.relative_to(ROOT / "agents" / "configs")) for _, _, p in _shipped_configs()])
def test_every_shipped_config_fits_four_envs(task: str, algo: str, path: Path) -> None:
    """--n-envs 4 (a CI smoke run on 2 cores) with any shipped config: an on-policy batch larger than the
    rollout is lowered to it, with a note; the model's keyword arguments then build."""
    from agents.algos import fit_to_rollout, model_kwargs
    from agents.config import load_config

    if algo in ("recurrent_ppo", "tqc"):
        pytest.importorskip("sb3_contrib")
    cfg = load_config(str(path), task, algo)
    fitted, notes = fit_to_rollout(cfg, 4)
    kw = model_kwargs(fitted, 4)
    if "n_steps" in kw and "batch_size" in kw:
        assert kw["batch_size"] == min(cfg[algo]["batch_size"], kw["n_steps"] * 4)
        assert bool(notes) == (cfg[algo]["batch_size"] > kw["n_steps"] * 4)
    else:
        assert notes == [] and fitted is cfg


@pytest.mark.slow
def test_a_small_run_with_the_shipped_config(tmp_path: Path, capsys) -> None:
    """The shipped PPO config (batch 4096) with --n-envs 4 trains, saying what it changed: the batch lowered
    to the rollout and --total-timesteps rounded up to the whole rollouts SB3 collects (what the progress
    bar counts to); the learning curve of a run too short for an evaluation says so, with no warning."""
    import warnings

    out = tmp_path / "small"
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*[Nn]o artists with labels.*")
        assert train.main(["--task", "traverse", "--total-timesteps", "1500", "--n-envs", "4", "--out", str(out),
                           "--no-final-eval"]) == 0
    text = capsys.readouterr().out
    assert "note: ppo.batch_size 4096 is more than the rollout of --n-envs 4 x n_steps 256 = 1024" in text
    assert "note: --total-timesteps 1500: SB3 collects whole rollouts, so 2048 env steps are trained" in text
    assert json.loads((out / "config.json").read_text())["ppo"]["batch_size"] == 1024
    assert json.loads((out / "timing.json").read_text())["total_timesteps"] == 2048
    assert (out / "learning_curve.png").is_file()
