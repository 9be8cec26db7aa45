"""Bad input caught where the parameter files enter (issue 12): every case of the campaign that was accepted
before, now a ParameterError (an HeliManInputError) that names the file, the key, the value and what is
allowed. Variants are the packaged text edited into tmp_path."""

from __future__ import annotations

from dataclasses import replace

import pytest

from heliman_env.errors import HeliManInputError
from heliman_env.model import ParameterError, Plant, load_aircraft, load_deck
from heliman_env.model.free_region import contains
from heliman_env.model.geometry import inside_free_region
from heliman_env.model.params import validate_deck
from heliman_env.model.params.schema import check_value
from tests.model.test_params import AIRCRAFT_TEXT, DECK_TEXT, aircraft_error, deck_error, edited, write


def test_parameter_error_is_the_projects_input_error():
    assert issubclass(ParameterError, HeliManInputError) and issubclass(ParameterError, ValueError)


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


@pytest.mark.parametrize(("pose", "ok"), [("[18.0, 0.0, 0.0]", True), ("[-11.9, 6.4, 0.0]", True),
                                          ("[1e6, 0.0, 0.0]", False), ("[18.0, 3.1, 0.0]", False),
                                          ("[-12.5, 0.0, 0.0]", False), ("[25.6, 0.0, 0.0]", False)])
def test_the_stow_pose_must_lie_in_the_free_region(tmp_path, pose, ok):
    """The frigate's free region: the deck x in [-12, 10.5], |y| <= 6.5, and the hangar to x = 25.5 with
    |y| <= 3 (hangar 6 m wide); the poses are chosen on either side of those edges."""
    old = "stow_pose = [18.0, 0.0, 0.0]"
    if ok:
        assert load_deck(write(tmp_path, edited(DECK_TEXT, old, f"stow_pose = {pose}"))).stow_pose[0] == float(
            pose.strip("[]").split(",")[0])
    else:
        msg = deck_error(tmp_path, old, f"stow_pose = {pose}")
        assert "geometry.stow_pose" in msg and "free region" in msg and "hangar" in msg


def test_free_region_is_one_definition_for_the_deck_file_and_the_kernels(deck):
    """The deck check (plain Python) and the compiled clearance kernel agree at points on a grid."""
    from heliman_env.model.plant import aircraft_parameter_row

    p, _ = aircraft_parameter_row(load_aircraft(), deck)
    for x in (-12.5, -12.0, 0.0, 10.5, 10.6, 25.5, 25.6):
        for y in (-6.6, -6.5, -3.1, -3.0, 0.0, 2.9, 6.5, 6.6):
            assert inside_free_region(x, y, p) == contains(x, y, deck.deck_x[0], deck.deck_y[0], deck.deck_y[1],
                                                           deck.hangar_door_x, deck.hangar_back_x,
                                                           deck.hangar_width / 2) == deck.contains(x, y)


@pytest.mark.parametrize(("field", "key"), [("friction", "surface.friction"), ("friction_wet", "surface.friction_wet"),
                                            ("gravity", "air.gravity"), ("rsd_max_force", "rsd.max_force")])
def test_deck_values_the_model_divides_by_must_be_positive(deck, field, key):
    with pytest.raises(ParameterError, match=rf"{key} = 0\.0 is invalid: must be positive"):
        validate_deck(replace(deck, **{field: 0.0}))


def test_friction_zero_in_a_deck_file_is_refused(tmp_path):
    msg = deck_error(tmp_path, "friction = 0.8 ", "friction = 0.0 ")
    assert "surface.friction = 0.0" in msg and "positive" in msg


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("hangar_door_width = 5.0", "hangar_door_width = 7.0", "hangar_door_width = 7.0 is invalid: at most hangar_width"),
    ("hangar_door_width = 5.0", "hangar_door_width = 14.0", "must fit between the deck edges"),
    ("hangar_door_x = 10.5", "hangar_door_x = 11.0", "the hangar face must lie on the deck"),
    ("velocity = [0.0, 0.0]", "velocity = [1e6, 0.0]", "ship.velocity"),
    ("roll_amplitude_deg = [0.0]", "roll_amplitude_deg = [95.0]", "between -90 and 90"),
])
def test_deck_geometry_and_ranges_are_checked(tmp_path, old, new, expected):
    assert expected in deck_error(tmp_path, old, new)


def test_outline_must_hold_the_cm(tmp_path):
    msg = aircraft_error(tmp_path, "nose_ahead_of_cm = 5.6", "nose_ahead_of_cm = 20.0")
    assert "outline.nose_ahead_of_cm = 20.0" in msg and "inside the folded outline" in msg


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


def test_plant_argument_errors_are_parameter_errors(aircraft, deck):
    with pytest.raises(ParameterError, match=r"dt=0\.5"):
        Plant(aircraft, deck, dt=0.5)
    with pytest.raises(ParameterError, match="num_envs"):
        Plant(aircraft, deck, num_envs=0)
    plant = Plant(aircraft, deck)
    with pytest.raises(ParameterError, match="castor_mode=2"):
        plant.reset(castor_mode=2)


def test_a_degenerate_tire_is_refused(tmp_path):
    msg = aircraft_error(tmp_path, "width = 0.254", "width = 1e-300")
    assert "tire 'main_left'" in msg and "non-finite or non-positive Smiley-Horne properties" in msg
