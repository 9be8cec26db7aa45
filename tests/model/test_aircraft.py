"""heliman_env/model/params/aircraft.py: an aircraft file's checks, each a ParameterError naming the file, the key,
the value and what is allowed (variants are the packaged text edited into tmp_path)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from heliman_env.model import ParameterError, load_aircraft
from tests.model.test_params import aircraft_error


def test_duplicate_tire_names_are_refused(tmp_path):
    msg = aircraft_error(tmp_path, 'name = "main_right"', 'name = "main_left"')
    assert "tires[1].name = 'main_left'" in msg and "tires[0]" in msg and "own name" in msg
    a = load_aircraft()
    twin = replace(a, tires=(a.tires[0], a.tires[0], *a.tires[2:]))
    with pytest.raises(ParameterError, match="'main_left' is given to 2 tires"):
        twin.replace()  # a programmatic Aircraft is validated too


def test_tire_names_must_be_column_names(tmp_path):
    msg = aircraft_error(tmp_path, 'name = "main_right"', 'name = "main right,x"')
    assert "tires[1].name" in msg and "letters, digits and underscores" in msg


def test_outline_must_hold_the_cm(tmp_path):
    msg = aircraft_error(tmp_path, "nose_ahead_of_cm = 5.6", "nose_ahead_of_cm = 20.0")
    assert "outline.nose_ahead_of_cm = 20.0" in msg and "inside the folded outline" in msg


def test_a_degenerate_tire_is_refused(tmp_path):
    msg = aircraft_error(tmp_path, "width = 0.254", "width = 1e-300")
    assert "tire 'main_left'" in msg and "non-finite or non-positive Smiley-Horne properties" in msg
