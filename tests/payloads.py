"""Live code-execution payloads for the tests that prove no data file runs code: each, if run, creates a marker
file (the same effect as a shell command, with no shell)."""

from __future__ import annotations

import base64
import io
import json
import pickle
import zipfile
from pathlib import Path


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
