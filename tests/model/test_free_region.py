"""heliman_env/model/free_region.py: one definition of the deck's free region for the deck file's check and the
compiled clearance kernels."""

from __future__ import annotations

from heliman_env.model import load_aircraft
from heliman_env.model.free_region import contains
from heliman_env.model.geometry import inside_free_region


def test_free_region_is_one_definition_for_the_deck_file_and_the_kernels(deck):
    """The deck check (plain Python) and the compiled clearance kernel agree at points on a grid."""
    from heliman_env.model.plant import aircraft_parameter_row

    p, _ = aircraft_parameter_row(load_aircraft(), deck)
    for x in (-12.5, -12.0, 0.0, 10.5, 10.6, 25.5, 25.6):
        for y in (-6.6, -6.5, -3.1, -3.0, 0.0, 2.9, 6.5, 6.6):
            assert inside_free_region(x, y, p) == contains(x, y, deck.deck_x[0], deck.deck_y[0], deck.deck_y[1],
                                                           deck.hangar_door_x, deck.hangar_back_x,
                                                           deck.hangar_width / 2) == deck.contains(x, y)
