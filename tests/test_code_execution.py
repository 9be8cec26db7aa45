"""The six code-execution vectors of issue 12, each with a live payload, each refused (docs/security.md).

Every payload, if run, creates a marker file (the same effect as the shell command the campaign ran, with no
shell). Each test checks the refusal, its message, and that the marker does not exist afterwards. The SB3
zip payload is first shown live: SB3's own loader runs it (so the test can fail)."""

from __future__ import annotations

import base64
import io
import json
import pickle
import sys
import zipfile
from pathlib import Path

import pytest

from heliman_env.cli import main as heliman
from tests.test_cli import one_line


class _CreatesFile:
    """Unpickling this calls open(marker, "w"): any code could run in its place."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str, str]]:
        return (open, (str(self.marker), "w"))


def pickled_payload(marker: Path) -> bytes:
    return pickle.dumps(_CreatesFile(marker))


def sb3_zip_payload(marker: Path) -> bytes:
    """A model.zip as SB3 writes it: its `data` entry JSON, an object's value cloudpickled in base64."""
    data = {"policy_class": {":type:": "<class 'abc.ABCMeta'>",
                             ":serialized:": base64.b64encode(pickled_payload(marker)).decode()}}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("data", json.dumps(data))
        z.writestr("_stable_baselines3_version", "2.0.0")
    return buf.getvalue()


def pickled_run_folder(folder: Path, marker: Path) -> Path:
    """An old-format (SB3-pickled) run folder whose model.zip and vecnormalize.pkl both carry the payload."""
    folder.mkdir(parents=True)
    (folder / "model.zip").write_bytes(sb3_zip_payload(marker))
    (folder / "vecnormalize.pkl").write_bytes(pickled_payload(marker))
    return folder


def controller_scenario(path: Path, controller: str) -> Path:
    path.write_text('name = "shared"\nduration = 1.0\n[initial]\nx = 0.0\ny = 0.0\n'
                    f'[control]\ntype = "controller"\ncontroller = "{controller}"\ntask = "stow"\n')
    return path


def test_the_sb3_zip_payload_is_live(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.save_util import load_from_zip_file

    marker = tmp_path / "ran"
    zip_path = tmp_path / "model.zip"
    zip_path.write_bytes(sb3_zip_payload(marker))
    load_from_zip_file(zip_path)  # SB3's own loader: unpickles the data entry
    assert marker.exists()


@pytest.mark.parametrize("pickled", ["vecnormalize.pkl", "model.zip"])
def test_vectors_1_and_2_a_pickled_policy_folder_is_refused_unopened(tmp_path: Path, pickled: str) -> None:
    """Vector 1: vecnormalize.pkl read with pickle.load; vector 2: model.zip's cloudpickled data entry."""
    pytest.importorskip("torch")
    from agents.checkpoint import PolicyFileError
    from agents.policy import load_policy

    marker = tmp_path / "ran"
    folder = tmp_path / "shared"
    folder.mkdir()
    (folder / pickled).write_bytes(pickled_payload(marker) if pickled.endswith(".pkl") else sb3_zip_payload(marker))
    with pytest.raises(PolicyFileError, match=rf"holds {pickled}, pickles .* --trust-pickle {folder}"):
        load_policy(folder)
    assert not marker.exists()


def test_vector_3_a_scenario_naming_a_pickled_policy_is_refused(tmp_path: Path, capsys, monkeypatch) -> None:
    """`controller = "ppo:PATH"` in a shared scenario, run with a plain `heliman simulate shared.toml` from
    another folder: the path resolves beside the scenario, the folder is refused, nothing runs or is written."""
    pytest.importorskip("torch")
    marker = tmp_path / "ran"
    shared = tmp_path / "shared"
    pickled_run_folder(shared / "policy", marker)
    scenario = controller_scenario(shared / "shared.toml", "ppo:policy")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert heliman(["simulate", str(scenario), "--out", "run"]) == 2
    err = one_line(capsys, "simulate")
    assert f"{shared / 'policy'}: holds model.zip and vecnormalize.pkl" in err and "--trust-pickle" in err
    assert not marker.exists() and list(elsewhere.iterdir()) == []


def test_vector_4_a_module_callable_as_controller_is_refused(tmp_path: Path, capsys) -> None:
    """`--controller os:system -o 'command="..."'`: a name, not a module path; os.system is never called."""
    marker = tmp_path / "ran"
    assert heliman(["bench", "--task", "stow", "--controller", "os:system", "-o", f'command="touch {marker}"',
                    "--episodes", "1", "--out", str(tmp_path / "b")]) == 2
    assert "unknown controller 'os'" in one_line(capsys, "bench")
    assert not marker.exists() and not (tmp_path / "b").exists()


def test_vector_5_a_scenario_cannot_import_a_module_or_a_file(tmp_path: Path, capsys) -> None:
    """`controller = "this:s"` in a scenario imports nothing (importing `this` would print the Zen of
    Python); a controller file named by a scenario is refused too (the command line only may name one)."""
    had_this = "this" in sys.modules
    scenario = controller_scenario(tmp_path / "s.toml", "this:s")
    assert heliman(["simulate", str(scenario), "--out", str(tmp_path / "o1")]) == 2
    assert "unknown controller 'this'" in one_line(capsys, "simulate")
    assert ("this" in sys.modules) == had_this
    marker = tmp_path / "ran"
    code = tmp_path / "evil.py"
    code.write_text(f"open({str(marker)!r}, 'w')\nfrom heliman_env.controllers import Controller\n"
                    "class C(Controller):\n    pass\n")
    scenario = controller_scenario(tmp_path / "f.toml", f"{code}:C")
    assert heliman(["simulate", str(scenario), "--out", str(tmp_path / "o2")]) == 2
    assert "allowed on the command line only" in one_line(capsys, "simulate")
    assert not marker.exists() and not (tmp_path / "o1").exists() and not (tmp_path / "o2").exists()


def test_vector_6_resume_never_unpickles_a_checkpoint(tmp_path: Path, capsys) -> None:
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
