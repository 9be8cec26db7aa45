"""heliman_env/model/params/deck.py: a deck file's checks (the stow pose in the free region, the values the model
divides by, the geometry and its ranges), each a ParameterError naming the key."""

from __future__ import annotations

from dataclasses import replace

import pytest

from heliman_env.model import ParameterError, load_deck
from heliman_env.model.params import validate_deck
from tests.model.test_params import DECK_TEXT, deck_error, edited, write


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
