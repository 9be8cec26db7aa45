"""heliman_env/model/params/schema.py: the readers of every TOML and JSON file and command-line value turn
any text into data or into the project's input error (ParameterError) naming the source: huge integers,
deep nesting, bytes that are not UTF-8, oversized files; the value kinds (counts, bounded lists) and short
messages for long values."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from heliman_env.errors import HeliManInputError
from heliman_env.model import ParameterError, load_aircraft, load_deck
from heliman_env.model.params.schema import (
    check_value,
    parse_toml_text,
    parse_toml_value,
    read_json_file,
    read_toml_file,
)
from tests.model.test_params import AIRCRAFT_TEXT, aircraft_error

HUGE = "9" * (sys.get_int_max_str_digits() + 700)  # 5000 digits with Python's default limit of 4300


def test_an_integer_too_long_to_read_is_an_input_error_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "f.toml"
    path.write_text(f"duration = {HUGE}\n")
    with pytest.raises(ParameterError, match=rf"{re.escape(str(path))}: an integer of more than \d+ digits"):
        read_toml_file(path)
    with pytest.raises(ParameterError, match=r"src\.toml: an integer"):
        parse_toml_text(f"[a]\nb = [1, {HUGE}]\n", "src.toml")


def test_a_command_line_value_is_toml_or_its_text_and_never_a_traceback() -> None:
    assert parse_toml_value("2.5", "-o k") == 2.5
    assert parse_toml_value("[1, 2]", "-o k") == [1, 2]
    assert parse_toml_value("abc", "-o k") == "abc"
    assert parse_toml_value("[" * 5000, "-o k") == "[" * 5000
    with pytest.raises(ParameterError, match="-o k: an integer of more than"):
        parse_toml_value(HUGE, "-o k")


@pytest.mark.parametrize(("raw", "expected"), [
    (b'{"a": ' + HUGE.encode() + b"}", "an integer of more than"),
    (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    (b'{"a": 1', "not valid JSON"),
    (b'{"a": "\xff"}', "not UTF-8"),
])  # fmt: skip
def test_a_json_file_that_cannot_be_read_is_an_input_error_naming_it(tmp_path: Path, raw: bytes,
                                                                     expected: str) -> None:
    path = tmp_path / "f.json"
    path.write_bytes(raw)
    with pytest.raises(ParameterError, match=expected) as err:
        read_json_file(path, "record")
    assert str(path) in str(err.value) and len(str(err.value)) < 300
    assert read_json_file(_write(tmp_path, b"{\"a\": [1, 2.5]}")) == {"a": [1, 2.5]}


def _write(folder: Path, raw: bytes) -> Path:
    path = folder / "ok.json"
    path.write_bytes(raw)
    return path


def test_a_list_of_numbers_is_bounded() -> None:
    from heliman_env.model.params.schema import MAX_LIST, check_value

    assert check_value("d.toml", "roll_period_s", [8.0, 9.0], "list") == (8.0, 9.0)
    with pytest.raises(ParameterError, match=rf"d\.toml: roll_period_s = .* at most {MAX_LIST} numbers"):
        check_value("d.toml", "roll_period_s", [8.0] * (MAX_LIST + 1), "list")


def test_parameter_error_is_the_projects_input_error():
    assert issubclass(ParameterError, HeliManInputError) and issubclass(ParameterError, ValueError)


def test_non_utf8_file_is_named(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(AIRCRAFT_TEXT.replace("# ", "# caf\xe9 ", 1).encode("latin-1"))
    with pytest.raises(ParameterError, match=r"latin1\.toml: not UTF-8 text \(byte \d+"):
        load_aircraft(path)


def test_toml_nested_50000_deep_is_a_parameter_error_not_a_recursion_error(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("a = " + "[" * 50_000 + "]" * 50_000 + "\n")
    with pytest.raises(ParameterError, match=r"deep\.toml: not valid TOML: .*nested too deeply"):
        load_deck(path)


def test_huge_integers_and_long_values_give_short_messages(tmp_path):
    msg = aircraft_error(tmp_path, "castor_mass = 60.0 ", f"castor_mass = {10**400} ")
    assert "mass.castor_mass" in msg and "finite number" in msg and len(msg) < 400
    with pytest.raises(ParameterError, match=r"x = 'aaa.*\.\.\. is invalid"):
        check_value("f.toml", "x", "a" * 10_000, "float")


@pytest.mark.parametrize(("value", "ok"), [(0, True), (7, True), (1.5, False), (1.0, False), (True, False),
                                           (-1, False), ("1", False)])
def test_count_kind_takes_integers_only(value, ok):
    if ok:
        assert check_value("s.toml", "seed", value, "count") == value
    else:
        with pytest.raises(ParameterError, match=r"s\.toml: seed = .* is invalid: expected an integer >= 0"):
            check_value("s.toml", "seed", value, "count")
