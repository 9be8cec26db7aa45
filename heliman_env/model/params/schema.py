"""The parameter-file schema: value kinds, sections with defaults, TOML reading; errors that name the file,
the field, the value and what is allowed (ParameterError). Shared by the aircraft, deck, scenario and
conditions files."""

from __future__ import annotations

import json
import math
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import HeliManInputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class ParameterError(HeliManInputError):
    """A parameter file or value is invalid; the message names the field, the value and what is allowed."""


REQUIRED = object()
"""Default of a schema field that must be given."""

MAX_FILE_BYTES = 16 * 2**20
"""Largest parameter file read (16 MiB): far beyond any real one, small enough to never exhaust memory."""
MAX_LIST = 64
"""Longest list of numbers in a parameter file (lock angles, deck-motion sinusoids: each entry is a term the
model evaluates at every step; the shipped files have at most 3)."""


def short_repr(value: Any, limit: int = 80) -> str:
    """repr(value) cut to `limit` characters, so that a huge value does not flood an error message."""
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # a structure nested too deeply, an int too long to print
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def key_text(key: Any) -> str:
    """A file's key as an error message shows it: bare when it is a plain name, else its short repr."""
    if isinstance(key, str) and len(key) <= 60 and key.replace("_", "a").replace("-", "a").isalnum():
        return key
    return short_repr(key, 60)


def finite_number(v: Any) -> float | None:
    """float(v) if v is a finite real number (bool excluded), else None."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        return None
    try:
        f = float(v)
    except (OverflowError, ValueError):
        return None
    return f if math.isfinite(f) else None


def integer(v: Any) -> int | None:
    """int(v) if v is an integer (Python or numpy; bool and floats excluded), else None."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        return None
    return int(v)


def check_value(source: str, path: str, value: Any, kind: str) -> Any:
    """`value` checked against a kind: str, bool, float, positive, nonnegative, count (an integer >= 0),
    vecN (N numbers), vecN+ (N positive numbers), list (numbers)."""
    def fail(allowed: str) -> ParameterError:
        return ParameterError(f"{source}: {path} = {short_repr(value)} is invalid: {allowed}")

    def number(v: Any) -> float:
        f = finite_number(v)
        if f is None:
            raise fail("expected a finite number")
        return f

    if kind == "str":
        if not isinstance(value, str):
            raise fail("expected a string")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise fail("expected true or false")
        return value
    if kind == "float":
        return number(value)
    if kind == "positive":
        v = number(value)
        if v <= 0:
            raise fail("must be positive")
        return v
    if kind == "nonnegative":
        v = number(value)
        if v < 0:
            raise fail("must be zero or positive")
        return v
    if kind == "count":
        n = integer(value)
        if n is None or n < 0:
            raise fail("expected an integer >= 0 (no fraction, no quotes)")
        return n
    if kind.startswith("vec"):
        n = int(kind[3])
        positive = kind.endswith("+")
        if not isinstance(value, list) or len(value) != n:
            raise fail(f"expected a list of {n} numbers")
        out = tuple(number(v) for v in value)
        if positive and any(v <= 0 for v in out):
            raise fail("every component must be positive")
        return out
    if kind == "list":
        if not isinstance(value, list) or len(value) > MAX_LIST:
            raise fail(f"expected a list of at most {MAX_LIST} numbers")
        return tuple(number(v) for v in value)
    raise AssertionError(kind)


def check_section(source: str, name: str, data: Any, schema: dict[str, tuple[str, Any]]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ParameterError(f"{source}: [{name}] must be a table, got {short_repr(data)}")
    unknown = sorted(set(data) - set(schema), key=str)
    if unknown:
        raise ParameterError(
            f"{source}: unknown key {name + '.' if name else ''}{key_text(unknown[0])}; allowed keys: "
            f"{', '.join(schema)}"
        )
    out: dict[str, Any] = {}
    for key, (kind, default) in schema.items():
        path = f"{name}.{key}" if name else key
        if key not in data:
            if default is REQUIRED:
                raise ParameterError(f"{source}: missing key {path} ({kind})")
            out[key] = default
        else:
            out[key] = check_value(source, path, data[key], kind)
    return out


_KIND_NAMES = {"aircraft": "aircraft", "decks": "deck", "scenarios": "scenario", "conditions": "conditions",
               "suites": "suite"}


def _huge_integer(source: str) -> ParameterError:
    return ParameterError(f"{source}: an integer of more than {sys.get_int_max_str_digits()} digits (Python's "
                          "limit for reading one, far beyond any setting)")


def parse_toml_text(text: str, source: str) -> dict[str, Any]:
    """TOML text parsed, every failure a ParameterError naming `source`."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError(f"{source}: not valid TOML: arrays or tables nested too deeply") from None
    except ValueError:  # int() refuses more than sys.get_int_max_str_digits() digits
        raise _huge_integer(source) from None


def parse_toml_value(raw: str, source: str) -> Any:
    """A command-line value (`-o key=VALUE`, `--grid KEY=V1,V2`) read as TOML (a number, boolean, string,
    array or inline table); text that is not TOML is the string itself. An integer too long to read is a
    ParameterError naming `source`."""
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        return raw
    except ValueError:
        raise _huge_integer(source) from None


def read_json_file(path: str | Path, what: str = "file", error: type[Exception] = ParameterError) -> Any:
    """A JSON file of a run or policy folder, parsed; a missing, unreadable, too large (MAX_FILE_BYTES),
    non-UTF-8 or invalid file (also: nested too deeply, an integer too long to read) is `error` naming it."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(f"{path}: {size} bytes: a {what} is at most {MAX_FILE_BYTES} bytes")
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        return json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not valid JSON (not UTF-8 text at byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise error(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise error(f"{path}: not valid JSON (arrays or objects nested too deeply)") from None
    except ValueError:
        raise error(f"{path}: not valid JSON (an integer of more than {sys.get_int_max_str_digits()} "
                    "digits)") from None


def read_toml_file(path: str | Path, what: str = "file") -> dict[str, Any]:
    """A TOML file on disk, parsed; a missing, unreadable, too large, non-UTF-8 or invalid file is a
    ParameterError naming it (`what` says what kind of file, for the message)."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"{what} {str(path)!r} does not exist")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ParameterError(f"{path}: {size} bytes: a {what} is at most {MAX_FILE_BYTES} bytes")
        raw = path.read_bytes()
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not UTF-8 text (byte {exc.start}: {raw[exc.start:exc.start + 1]!r}): TOML "
                             "files must be UTF-8") from None
    return parse_toml_text(text, str(path))


def read_toml(kind: str, name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    """A packaged parameter file by name (heliman_env/data/KIND/NAME.toml) or a .toml path: (data, source)."""
    what = _KIND_NAMES.get(kind, kind)
    if not isinstance(name_or_path, (str, Path)):
        raise ParameterError(f"{what} {short_repr(name_or_path)}: give a packaged name or a .toml path")
    path = Path(name_or_path)
    if path.suffix != ".toml":
        folder = resources.files("heliman_env") / "data" / kind
        name = str(name_or_path)
        packaged = folder / f"{name}.toml"
        if name.isidentifier() or name.replace("-", "_").isidentifier():  # a name, not a path to elsewhere
            if packaged.is_file():
                source = f"{kind}/{name}.toml"
                return parse_toml_text(packaged.read_text(encoding="utf-8"), source), source
        available = sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")) if folder.is_dir() else []
        raise ParameterError(f"{what} {short_repr(str(name_or_path))} not found: give a .toml path or one of "
                             f"{available}")
    return read_toml_file(path, f"{what} file"), str(path)
