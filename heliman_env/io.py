"""Output files written so that nothing is lost or half-written: `atomic_file` (a temporary file renamed onto
the target), `write_json`, and `RunFolder` (a whole output folder staged and then put in place, never
overwriting an existing one without force). The bottom of the import graph: standard library only."""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _default_mode(path: Path, directory: bool) -> None:
    """Give a file or folder made by tempfile (0600 / 0700) the permissions a plain open() / mkdir() would
    have under the process umask, so a published run is as readable as any other file."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


class atomic_file:
    """Context manager: yields a temporary path next to `path`, renamed onto it on success."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def __enter__(self) -> Path:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        os.close(fd)
        self.tmp = Path(name)
        _default_mode(self.tmp, directory=False)
        return self.tmp

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[Iterable[float]]) -> None:
    """Write a table of numbers as CSV, atomically: a header of the column names, then each value as
    repr(float), which reads back bit for bit."""
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for row in rows:
            w.writerow([repr(float(v)) for v in row])


def write_columns_csv(path: Path, columns: dict[str, Sequence[float]]) -> None:
    """`write_csv` of a dict of equal-length columns (a history from `HistoryRecorder.to_arrays`)."""
    names = list(columns)
    write_csv(path, names, zip(*(columns[c] for c in names)))


def _json_value(value: Any) -> Any:
    """A value json cannot encode: numpy scalars and arrays (duck-typed by `tolist`, so that a numpy bool is
    written as true/false and a float64 as a number, not as the strings "True" or "1.0"), else its str."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def write_json(path: Path, data: dict[str, Any]) -> None:
    with atomic_file(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=_json_value) + "\n")


class RunFolder:
    """An output folder written as a whole: files go to a hidden staging folder that replaces `path` only
    when the run completes. An existing non-empty folder is kept unless force is given."""

    def __init__(self, path: str | Path, force: bool = False) -> None:
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise FileExistsError(f"output folder {str(self.path)!r} is an existing file: choose another --out")
        if self.path.exists() and any(self.path.iterdir()) and not force:
            raise FileExistsError(f"output folder {str(self.path)!r} exists and is not empty: use --force to "
                                  "overwrite it or choose another --out")
        self.force = force

    def __enter__(self) -> Path:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.staging = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.", dir=self.path.parent))
        _default_mode(self.staging, directory=True)
        return self.staging

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            return
        if self.path.exists():
            old = self.path.with_name(f".{self.path.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(self.path, old)
            os.replace(self.staging, self.path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(self.staging, self.path)
