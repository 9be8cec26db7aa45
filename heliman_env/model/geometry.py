"""Deck and hangar geometry: the boundary of the free region, the aircraft's folded outline and its signed
clearance to the deck edges, the hangar face (door frame), the hangar walls and the back wall.

The free region is the flight deck rectangle (x up to the hangar face) joined through the door to the
hangar rectangle. Obstacles are the eight boundary segments; the clearance is the smallest distance
between the outline's edges and any obstacle, made negative when a corner of the outline lies outside
the free region. A clearance <= 0 means the outline touches or crosses a boundary.

This is the one definition of the deck outline and of the folded outline: the plant computes the
clearance of every aircraft at the end of each step (`record_clearance`, readout columns `clearance` and
`clearance_obstacle`), and the renderer and the reports draw `obstacle_segments` and `outline_corners`.
"""

from __future__ import annotations

import math

import numpy as np

from . import free_region
from . import layout as L
from ._jit import jit
from .params import Aircraft, Deck

_contains = jit(free_region.contains)

N_OBSTACLES = 8
OFF_DECK_OBSTACLES = 3  # the first three segments are deck edges (aft, port, starboard)
OBSTACLE_NAMES = ("deck aft edge", "deck port edge", "deck starboard edge", "hangar face, port of the door",
                  "hangar face, starboard of the door", "hangar port wall", "hangar starboard wall",
                  "hangar back wall")


def obstacle_segments(deck: Deck) -> np.ndarray:
    """(8, 4) array of boundary segments (x0, y0, x1, y1), deck frame, m: deck aft, port and starboard
    edges, hangar face port and starboard of the door, hangar side walls, back wall (`OBSTACLE_NAMES`)."""
    row = np.zeros(L.NP)
    for name, value in geometry_parameters(None, deck).items():
        row[getattr(L, "P_" + name)] = value
    return np.array([obstacle_segment(k, row) for k in range(N_OBSTACLES)], dtype=float)


def outline_box(aircraft: Aircraft) -> np.ndarray:
    """(3,) folded outline: nose ahead of the c.m., tail behind it (positive), half width, m."""
    return np.array([aircraft.outline_nose, aircraft.outline_length - aircraft.outline_nose,
                     aircraft.outline_width / 2])


def outline_corners(x: float, y: float, heading: float, aircraft: Aircraft) -> np.ndarray:
    """(4, 2) corners of the folded outline in the deck frame, m, counter-clockwise from the nose on the
    port side: nose port, tail port, tail starboard, nose starboard (the order `outline_clearance` uses)."""
    nose, tail, hw = outline_box(aircraft)
    c, s = math.cos(heading), math.sin(heading)
    local = np.array([[nose, hw], [-tail, hw], [-tail, -hw], [nose, -hw]])
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]])


def geometry_parameters(aircraft: Aircraft | None, deck: Deck) -> dict[str, float]:
    """The plant parameters (layout P_OUTLINE_*, P_DECK_*, P_HANGAR_*) of the outline (if an aircraft is
    given) and of the free region."""
    outline = {}
    if aircraft is not None:
        nose, tail, hw = outline_box(aircraft)
        outline = {"OUTLINE_NOSE": nose, "OUTLINE_TAIL": tail, "OUTLINE_HALF_WIDTH": hw}
    return {**outline, "DECK_X0": deck.deck_x[0], "DECK_X1": deck.deck_x[1], "DECK_Y0": deck.deck_y[0],
            "DECK_Y1": deck.deck_y[1], "HANGAR_DOOR_X": deck.hangar_door_x, "HANGAR_BACK_X": deck.hangar_back_x,
            "HANGAR_HALF_DOOR": deck.hangar_door_width / 2, "HANGAR_HALF_WIDTH": deck.hangar_width / 2}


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
def obstacle_segment(k, p):
    """Boundary segment k (x0, y0, x1, y1), deck frame, m, from parameter row p: the rows of
    `obstacle_segments` in the same order."""
    x0 = p[L.P_DECK_X0]
    y0 = p[L.P_DECK_Y0]
    y1 = p[L.P_DECK_Y1]
    door = p[L.P_HANGAR_DOOR_X]
    back = p[L.P_HANGAR_BACK_X]
    half_door = p[L.P_HANGAR_HALF_DOOR]
    half_hangar = p[L.P_HANGAR_HALF_WIDTH]
    if k == 0:
        return x0, y0, x0, y1
    if k == 1:
        return x0, y1, door, y1
    if k == 2:
        return x0, y0, door, y0
    if k == 3:
        return door, half_door, door, y1
    if k == 4:
        return door, y0, door, -half_door
    if k == 5:
        return door, half_hangar, back, half_hangar
    if k == 6:
        return door, -half_hangar, back, -half_hangar
    return back, -half_hangar, back, half_hangar


@jit
def inside_free_region(px, py, p):
    """True if the point (deck frame, m) lies on the deck (up to the hangar face) or in the hangar, for the
    region of parameter row p (free_region.contains)."""
    return _contains(px, py, p[L.P_DECK_X0], p[L.P_DECK_Y0], p[L.P_DECK_Y1], p[L.P_HANGAR_DOOR_X],
                     p[L.P_HANGAR_BACK_X], p[L.P_HANGAR_HALF_WIDTH])


@jit
def outline_clearance(x, y, heading, p):
    """Signed clearance of the folded outline at pose (x, y, heading) and the nearest obstacle's index, for
    the outline and free region of parameter row p.

    Returns (clearance m, obstacle index); the clearance is negative when a corner is outside the free
    region."""
    yy = y
    c = math.cos(heading)
    s = math.sin(heading)
    lx0 = p[L.P_OUTLINE_NOSE]
    lx1 = -p[L.P_OUTLINE_TAIL]
    hw = p[L.P_OUTLINE_HALF_WIDTH]
    cx0 = x + c * lx0 - s * hw
    cy0 = yy + s * lx0 + c * hw
    cx1 = x + c * lx1 - s * hw
    cy1 = yy + s * lx1 + c * hw
    cx2 = x + c * lx1 + s * hw
    cy2 = yy + s * lx1 - c * hw
    cx3 = x + c * lx0 + s * hw
    cy3 = yy + s * lx0 - c * hw
    best = 1e9
    nearest = -1
    for k in range(N_OBSTACLES):
        sx0, sy0, sx1, sy1 = obstacle_segment(k, p)
        d = min(
            min(segment_distance(cx0, cy0, cx1, cy1, sx0, sy0, sx1, sy1),
                segment_distance(cx1, cy1, cx2, cy2, sx0, sy0, sx1, sy1)),
            min(segment_distance(cx2, cy2, cx3, cy3, sx0, sy0, sx1, sy1),
                segment_distance(cx3, cy3, cx0, cy0, sx0, sy0, sx1, sy1)),
        )
        if d < best:
            best = d
            nearest = k
    inside = (inside_free_region(cx0, cy0, p) and inside_free_region(cx1, cy1, p)
              and inside_free_region(cx2, cy2, p) and inside_free_region(cx3, cy3, p))
    return (best if inside else -best), nearest


@jit
def record_clearance(y, p, out):
    """The clearance of the outline at the pose of state row y (layout Y_*) into out[O_CLEARANCE], m, and the
    nearest obstacle's index into out[O_CLEARANCE_OBSTACLE]."""
    clearance, nearest = outline_clearance(y[L.Y_X], y[L.Y_Y], y[L.Y_PSI], p)
    out[L.O_CLEARANCE] = clearance
    out[L.O_CLEARANCE_OBSTACLE] = nearest
