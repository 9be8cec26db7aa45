"""Parameter files: the packaged aircraft and deck load, and every kind of bad file raises ParameterError
naming the field and the offending value (variants are the packaged text edited into tmp_path).

The manufacturer-frame file is written from the SI file by an independent conversion (fuselage station
increasing aft, buttline positive to starboard, inches) and must load to the same helicopter-frame
geometry.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from heliman_env.model import ParameterError, load_aircraft, load_deck
from heliman_env.model.params import Aircraft, Deck
from heliman_env.sim.validation.hand import hand_station_loads as lever_rule_loads

INCH = 0.0254
G = 9.81


def packaged_text(kind: str, name: str) -> str:
    return (resources.files("heliman_env") / "data" / kind / f"{name}.toml").read_text()


AIRCRAFT_TEXT = packaged_text("aircraft", "sh60b")
DECK_TEXT = packaged_text("decks", "frigate")


def edited(text: str, old: str, new: str) -> str:
    """Replace one exact, unique line fragment of the packaged text (fails loudly if it is not there)."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times in the packaged file"
    return text.replace(old, new)


def write(tmp_path: Path, text: str, name: str = "variant.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def aircraft_error(tmp_path: Path, old: str, new: str) -> str:
    with pytest.raises(ParameterError) as info:
        load_aircraft(write(tmp_path, edited(AIRCRAFT_TEXT, old, new)))
    return str(info.value)


def deck_error(tmp_path: Path, old: str, new: str) -> str:
    with pytest.raises(ParameterError) as info:
        load_deck(write(tmp_path, edited(DECK_TEXT, old, new)))
    return str(info.value)


def numbers_in(message: str) -> list[float]:
    return [float(m) for m in re.findall(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", message)]


# ---------------------------------------------------------------------------------------- packaged files
def test_packaged_files_load():
    a = load_aircraft("sh60b")
    d = load_deck("frigate")
    assert isinstance(a, Aircraft) and isinstance(d, Deck)
    assert a.name == "SH-60B-class" and d.name == "frigate"
    assert a.total_mass == pytest.approx(9000.0)
    assert len(a.tires) == 4 and sum(t.on_castor for t in a.tires) == 2
    assert d.rsd_travel_x == (-3.0, 21.0) and d.rsd_travel_y == (-1.5, 1.5)
    assert a.lock_angles == (0.0,)
    assert d.stow_pose == (18.0, 0.0, 0.0)


def test_packaged_file_loads_identically_from_a_path(tmp_path):
    assert load_aircraft(write(tmp_path, AIRCRAFT_TEXT, "a.toml")) == load_aircraft("sh60b")
    assert load_deck(write(tmp_path, DECK_TEXT, "d.toml")) == load_deck("frigate")


def test_unknown_name_lists_what_exists():
    with pytest.raises(ParameterError) as info:
        load_aircraft("nope")
    assert "'nope'" in str(info.value) and "sh60b" in str(info.value)
    with pytest.raises(ParameterError) as info:
        load_deck("nope")
    assert "'nope'" in str(info.value) and "frigate" in str(info.value)


def test_unknown_name_message_names_the_kind_of_file():
    with pytest.raises(ParameterError) as info:
        load_aircraft("nope")
    assert str(info.value).startswith("aircraft 'nope' not found"), str(info.value)
    with pytest.raises(ParameterError) as info:
        load_deck("nope")
    assert str(info.value).startswith("deck 'nope' not found"), str(info.value)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        load_aircraft(tmp_path / "absent.toml")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_aircraft(write(tmp_path, AIRCRAFT_TEXT + "\n[mass\n"))


# ---------------------------------------------------------------------------------------- schema errors
def test_unknown_key(tmp_path):
    msg = aircraft_error(tmp_path, "castor_mass = 60.0 ", 'colour = "grey"\ncastor_mass = 60.0 ')
    assert "unknown key" in msg and "mass.colour" in msg
    msg = deck_error(tmp_path, "friction = 0.8 ", "frictoin = 0.7\nfriction = 0.8 ")
    assert "unknown key" in msg and "surface.frictoin" in msg


def test_unknown_section(tmp_path):
    msg = aircraft_error(tmp_path, "[probe]", "[paint]\ncolour = 1\n\n[probe]")
    assert "paint" in msg


def test_missing_key(tmp_path):
    msg = aircraft_error(tmp_path, "helicopter_yaw_inertia = 52000.0", "")
    assert "missing key" in msg and "mass.helicopter_yaw_inertia" in msg
    msg = deck_error(tmp_path, "max_force = 25000.0", "")
    assert "missing key" in msg and "rsd.max_force" in msg


@pytest.mark.parametrize(
    ("old", "new", "field", "value"),
    [
        ("helicopter_mass = 8940.0", 'helicopter_mass = "heavy"', "mass.helicopter_mass", "'heavy'"),
        ("castor_mass = 60.0", "castor_mass = true", "mass.castor_mass", "True"),
        ("position = [0.10, 0.0]", "position = 0.1", "probe.position", "0.1"),
        ("position = [1.50, 1.395]", "position = [1.50, 1.395, 0.0]", "tires[0].position", "[1.5, 1.395, 0.0]"),
        ('name = "main_left"', "name = 7", "tires[0].name", "7"),
    ],
)
def test_wrong_type(tmp_path, old, new, field, value):
    msg = aircraft_error(tmp_path, old, new)
    assert field in msg and value in msg, msg


def test_wrong_type_in_deck(tmp_path):
    msg = deck_error(tmp_path, "enabled = false", 'enabled = "no"')
    assert "deck_motion.enabled" in msg and "'no'" in msg


@pytest.mark.parametrize(
    ("old", "new", "field", "value"),
    [
        ("helicopter_mass = 8940.0", "helicopter_mass = -8940.0", "mass.helicopter_mass", "-8940.0"),
        ("castor_mass = 60.0", "castor_mass = -60.0", "mass.castor_mass", "-60.0"),
        ("castor_yaw_inertia = 3.0", "castor_yaw_inertia = 0.0", "mass.castor_yaw_inertia", "0.0"),
        ("stiffness = [2.0e6, 2.0e6]", "stiffness = [-2.0e6, 2.0e6]", "probe.stiffness", "-2000000.0"),
        ("soft_stiffness = [5.0e4, 5.0e4]", "soft_stiffness = [5.0e4, 0.0]", "probe.soft_stiffness", "0.0"),
        ("stiffness = 2.0e5", "stiffness = -2.0e5", "tail_probe.stiffness", "-200000.0"),
        ("lateral_damping = 5000.0", "lateral_damping = -5000.0", "tire_types.main.lateral_damping", "-5000.0"),
        ("width = 0.254", "width = -0.254", "tire_types.main.width", "-0.254"),
    ],
)
def test_negative_or_zero_physical_values(tmp_path, old, new, field, value):
    msg = aircraft_error(tmp_path, old, new)
    assert field in msg and value in msg, msg


def test_negative_deck_values(tmp_path):
    msg = deck_error(tmp_path, "max_force = 25000.0", "max_force = -25000.0")
    assert "rsd.max_force" in msg and "-25000.0" in msg
    msg = deck_error(tmp_path, "rolling_resistance = 0.025", "rolling_resistance = -0.025")
    assert "surface.rolling_resistance" in msg and "-0.025" in msg
    msg = deck_error(tmp_path, "travel_y = [-1.5, 1.5]", "travel_y = [1.5, -1.5]")
    assert "rsd.travel_y" in msg and "1.5" in msg


def test_soft_probe_stiffer_than_the_stiff_branch(tmp_path):
    msg = aircraft_error(tmp_path, "soft_stiffness = [5.0e4, 5.0e4]", "soft_stiffness = [5.0e6, 5.0e4]")
    assert "probe.stiffness" in msg and "probe.soft_stiffness" in msg and "5000000.0" in msg


def test_bad_choices(tmp_path):
    msg = aircraft_error(tmp_path, 'station = "main_left"', 'station = "nose"')
    assert "tires[0].station" in msg and "'nose'" in msg
    msg = aircraft_error(tmp_path, 'smiley_horne_type = "VII"\nlateral_damping = 5000.0',
                         'smiley_horne_type = "IX"\nlateral_damping = 5000.0')
    assert "tire_types.main.smiley_horne_type" in msg and "'IX'" in msg
    msg = aircraft_error(tmp_path, 'frame = "body"\n', 'frame = "metric"\n')
    assert "frame" in msg and "'metric'" in msg


# ---------------------------------------------------------------------------------------- physical checks
def hand_station_loads(m_heli: float, m_castor: float, y_left: float, y_right: float) -> tuple[float, ...]:
    """Loads of main left, main right and the tail station, N: vertical balance and pitch about the
    helicopter c.m. (castor weight at its c.m. 3.43 m aft) by the shared lever rule, then roll (both
    weights on the centreline)."""
    x_main, x_tail, x_castor = 1.50, -3.53, -3.43
    mains, tail = lever_rule_loads((m_heli + m_castor) * G, m_castor * G, x_main, x_tail, x_castor)
    left = mains * -y_right / (y_left - y_right)
    return left, mains - left, tail


def test_tire_load_beyond_the_smiley_horne_range(tmp_path):
    """50 t: a main tire carries about 171 kN, past the 142 kN at which d_z / 2r reaches 0.2."""
    left, _, _ = hand_station_loads(50000.0, 60.0, 1.395, -1.395)
    msg = aircraft_error(tmp_path, "helicopter_mass = 8940.0", "helicopter_mass = 50000.0")
    assert "'main_left'" in msg and "Smiley-Horne range" in msg
    assert any(abs(v - left) <= 1.0 for v in numbers_in(msg)), (left, msg)


def test_cm_outside_the_gear_triangle(tmp_path):
    """Both main wheels moved to starboard of the c.m.: the roll balance needs a negative load on the
    outer one (main_right), which the gear cannot take."""
    text = edited(AIRCRAFT_TEXT, "position = [1.50, 1.395]", "position = [1.50, -0.5]")
    text = edited(text, "position = [1.50, -1.395]", "position = [1.50, -3.0]")
    left, right, _ = hand_station_loads(8940.0, 60.0, -0.5, -3.0)
    assert right < 0 < left
    with pytest.raises(ParameterError) as info:
        load_aircraft(write(tmp_path, text))
    msg = str(info.value)
    assert "'main_right'" in msg and "support triangle" in msg
    assert any(abs(v - right) <= 1.0 for v in numbers_in(msg)), (right, msg)


def test_replace_revalidates():
    a = load_aircraft("sh60b")
    with pytest.raises(ParameterError, match="castor_mass"):
        a.replace(castor_mass=-1.0)
    heavier = a.replace(helicopter_mass=9500.0)
    assert heavier.static_tire_loads(G).sum() == pytest.approx(9560.0 * G, rel=1e-12)


# ---------------------------------------------------------------------------------------- manufacturer frame
CM_STATION = 352.25  # in, fuselage station of the c.m. (arbitrary reference for the test)
CM_BUTTLINE = 1.75  # in, c.m. slightly to starboard of the buttline origin


def to_manufacturer(x: float, y: float) -> tuple[float, float]:
    """Helicopter frame (m, x to the nose, y to port) -> [fuselage station, buttline] in inches
    (station increasing aft, buttline positive to starboard)."""
    return CM_STATION - x / INCH, CM_BUTTLINE - y / INCH


def fmt(point: tuple[float, float]) -> str:
    return f"[{point[0]!r}, {point[1]!r}]"


def manufacturer_text() -> str:
    t = edited(AIRCRAFT_TEXT, 'frame = "body"\n',
               f'frame = "manufacturer"\n\n[reference]\ncm_station = {CM_STATION!r}\ncm_buttline = {CM_BUTTLINE!r}\n')
    t = edited(t, "pivot = [-3.33, 0.0]", f"pivot = {fmt(to_manufacturer(-3.33, 0.0))}")
    t = edited(t, "position = [1.50, 1.395]", f"position = {fmt(to_manufacturer(1.50, 1.395))}")
    t = edited(t, "position = [1.50, -1.395]", f"position = {fmt(to_manufacturer(1.50, -1.395))}")
    t = edited(t, "position = [0.10, 0.0]", f"position = {fmt(to_manufacturer(0.10, 0.0))}")
    t = edited(t, "centre_of_pressure_x = [0.0, 0.0]",
               f"centre_of_pressure_x = {fmt(to_manufacturer(0.0, 0.0))}")
    t = edited(t, "centre_of_pressure_y = [-1.0, 0.0]",
               f"centre_of_pressure_y = {fmt(to_manufacturer(-1.0, 0.0))}")
    t = edited(t, "position = [-4.5, 0.0]", f"position = {fmt(to_manufacturer(-4.5, 0.0))}")
    return t  # tail tires stay metres about the pivot in the castor frame


def test_manufacturer_frame_converts_to_the_si_geometry(tmp_path):
    si = load_aircraft("sh60b")
    mf = load_aircraft(write(tmp_path, manufacturer_text()))
    # sanity on the direction conventions: the pivot is aft (larger station), main_left to port (smaller BL)
    pivot_fs, _ = to_manufacturer(-3.33, 0.0)
    left_fs, left_bl = to_manufacturer(1.50, 1.395)
    assert pivot_fs > CM_STATION > left_fs and left_bl < CM_BUTTLINE
    for field in ("castor_pivot", "probe_position", "centre_of_pressure_x", "centre_of_pressure_y",
                  "tail_probe_position", "castor_cm_from_pivot"):
        np.testing.assert_allclose(getattr(mf, field), getattr(si, field), rtol=0, atol=1e-12, err_msg=field)
    assert [t.name for t in mf.tires] == [t.name for t in si.tires]
    for tm, ts in zip(mf.tires, si.tires):
        np.testing.assert_allclose(mf.tire_position_in_helicopter_frame(tm),
                                   si.tire_position_in_helicopter_frame(ts), rtol=0, atol=1e-12, err_msg=ts.name)
        for gamma in (0.3, math.pi):
            np.testing.assert_allclose(mf.tire_position_in_helicopter_frame(tm, gamma),
                                       si.tire_position_in_helicopter_frame(ts, gamma), rtol=0, atol=1e-12)
    np.testing.assert_allclose(mf.static_tire_loads(G), si.static_tire_loads(G), rtol=1e-10)


def test_manufacturer_frame_needs_its_reference(tmp_path):
    text = edited(manufacturer_text(), f"cm_station = {CM_STATION!r}\n", "")
    with pytest.raises(ParameterError) as info:
        load_aircraft(write(tmp_path, text))
    assert "reference.cm_station" in str(info.value)
