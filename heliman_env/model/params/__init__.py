"""Aircraft and deck parameters: frozen dataclasses loaded from TOML, validated with errors that name the
file, the field, the value and what is allowed.

`schema` holds the value kinds and the TOML reading shared by every parameter file (aircraft, deck,
scenario), `aircraft` the aircraft and its gear, `deck` the deck, RSD, air and ship.
"""

from .aircraft import INCH, STATIONS, Aircraft, TireMount, load_aircraft, parse_aircraft, validate_aircraft
from .deck import MAX_WIND_SPEED, Deck, load_deck, parse_deck, validate_deck
from .schema import (
    REQUIRED,
    ParameterError,
    check_section,
    check_value,
    finite_number,
    integer,
    read_toml,
    short_repr,
    tomllib,
)

__all__ = [
    "INCH",
    "MAX_WIND_SPEED",
    "REQUIRED",
    "STATIONS",
    "Aircraft",
    "Deck",
    "ParameterError",
    "TireMount",
    "check_section",
    "check_value",
    "finite_number",
    "integer",
    "load_aircraft",
    "load_deck",
    "parse_aircraft",
    "parse_deck",
    "read_toml",
    "short_repr",
    "tomllib",
    "validate_aircraft",
    "validate_deck",
]
