"""The free region of a deck, the one definition: the flight deck rectangle (x from the aft edge up to the
hangar face, y between the deck edges) joined through the door to the hangar rectangle (x from the face
to the back wall, |y| within half the hangar width).

Plain Python on scalars, so that the deck file's checks (params/deck.py: the stow pose must lie inside)
use it without the plant, and geometry.py compiles the very same function for the clearance kernels.
"""

from __future__ import annotations


def contains(px, py, deck_x0, deck_y0, deck_y1, door_x, back_x, half_hangar):
    """True if the point (deck frame, m) lies on the deck (up to the hangar face) or in the hangar."""
    if px <= door_x:
        return deck_x0 <= px and deck_y0 <= py <= deck_y1
    return px <= back_x and abs(py) <= half_hangar
