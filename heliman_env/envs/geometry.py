"""Deck and hangar geometry for the tasks: the folded outline's clearance to the deck edges, the hangar
face (door frame), the hangar walls and the back wall (compiled, one env at a time).

The free region is the flight deck rectangle (x up to the hangar face) joined through the door to the
hangar rectangle. Obstacles are the eight boundary segments; the clearance is the smallest distance
between the outline's edges and any obstacle, made negative when a corner of the outline lies outside
the free region. A clearance <= 0 means the outline touches or crosses a boundary.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._jit import jit
from ..model.params import Aircraft, Deck

N_OBSTACLES = 8
OFF_DECK_OBSTACLES = 3  # the first three segments are deck edges (aft, port, starboard)


def obstacle_segments(deck: Deck) -> np.ndarray:
    """(8, 4) array of boundary segments (x0, y0, x1, y1), deck frame, m: deck aft, port and starboard
    edges, hangar face port and starboard of the door, hangar side walls, back wall."""
    x0, _x1 = deck.deck_x
    y0, y1 = deck.deck_y
    door, back = deck.hangar_door_x, deck.hangar_back_x
    half_door, half_hangar = deck.hangar_door_width / 2, deck.hangar_width / 2
    return np.array([
        [x0, y0, x0, y1],
        [x0, y1, door, y1],
        [x0, y0, door, y0],
        [door, half_door, door, y1],
        [door, y0, door, -half_door],
        [door, half_hangar, back, half_hangar],
        [door, -half_hangar, back, -half_hangar],
        [back, -half_hangar, back, half_hangar],
    ], dtype=float)  # fmt: skip


def free_region(deck: Deck) -> np.ndarray:
    """(7,) deck x0, x1, y0, y1, hangar door x, back x, hangar half width."""
    return np.array([*deck.deck_x, *deck.deck_y, deck.hangar_door_x, deck.hangar_back_x, deck.hangar_width / 2])


def outline_box(aircraft: Aircraft) -> np.ndarray:
    """(3,) folded outline: nose ahead of the c.m., tail behind it (positive), half width, m."""
    return np.array([aircraft.outline_nose, aircraft.outline_length - aircraft.outline_nose,
                     aircraft.outline_width / 2])


@jit
def point_segment_distance(px, py, x0, y0, x1, y1):
    """Distance from point (px, py) to segment (x0, y0)-(x1, y1), m."""
    dx = x1 - x0
    dy = y1 - y0
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else ((px - x0) * dx + (py - y0) * dy) / length2
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - (x0 + t * dx), py - (y0 + t * dy))


@jit
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@jit
def segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments AB and CD in the plane, m (0 when they intersect)."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and ((d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)):
        return 0.0
    return min(
        min(point_segment_distance(ax, ay, cx, cy, dx, dy), point_segment_distance(bx, by, cx, cy, dx, dy)),
        min(point_segment_distance(cx, cy, ax, ay, bx, by), point_segment_distance(dx, dy, ax, ay, bx, by)),
    )


@jit
def inside_free_region(px, py, region):
    """True if the point lies in the deck (up to the hangar face) or in the hangar."""
    if px <= region[4]:
        return region[0] <= px and region[2] <= py <= region[3]
    return px <= region[5] and abs(py) <= region[6]


@jit
def outline_clearance(x, y, heading, box, segments, region):
    """Signed clearance of the folded outline at pose (x, y, heading) and the nearest obstacle index.

    Returns (clearance m, obstacle index); clearance < 0 when a corner is outside the free region."""
    c = math.cos(heading)
    s = math.sin(heading)
    # corners counter-clockwise: nose port, tail port, tail starboard, nose starboard
    lx0 = box[0]
    lx1 = -box[1]
    hw = box[2]
    cx0 = x + c * lx0 - s * hw
    cy0 = y + s * lx0 + c * hw
    cx1 = x + c * lx1 - s * hw
    cy1 = y + s * lx1 + c * hw
    cx2 = x + c * lx1 + s * hw
    cy2 = y + s * lx1 - c * hw
    cx3 = x + c * lx0 + s * hw
    cy3 = y + s * lx0 - c * hw
    best = 1e9
    nearest = -1
    for k in range(segments.shape[0]):
        sx0 = segments[k, 0]
        sy0 = segments[k, 1]
        sx1 = segments[k, 2]
        sy1 = segments[k, 3]
        d = min(
            min(segment_distance(cx0, cy0, cx1, cy1, sx0, sy0, sx1, sy1),
                segment_distance(cx1, cy1, cx2, cy2, sx0, sy0, sx1, sy1)),
            min(segment_distance(cx2, cy2, cx3, cy3, sx0, sy0, sx1, sy1),
                segment_distance(cx3, cy3, cx0, cy0, sx0, sy0, sx1, sy1)),
        )
        if d < best:
            best = d
            nearest = k
    inside = (inside_free_region(cx0, cy0, region) and inside_free_region(cx1, cy1, region)
              and inside_free_region(cx2, cy2, region) and inside_free_region(cx3, cy3, region))
    return (best if inside else -best), nearest
