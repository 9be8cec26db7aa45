"""Drawing primitives of the top-down view (view/render.py): the palette, the world-to-pixel `View`, the
shapes pygame.draw lacks (dashed polylines, arrows, translucent polygons, hatching, the c.m. symbol) and
number formatting for the text panel.

pygame is imported here once, guarded (its greeting hidden; a missing pygame named with the extra that
installs it); the other view modules take it from here.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
try:
    import pygame
except ImportError as exc:  # pragma: no cover
    raise ImportError("rendering needs pygame: pip install 'heliman-gym[render]'") from exc

Color = tuple[int, int, int]
Point = tuple[int, int]

# ---------------------------------------------------------------- palette
SEA: Color = (20, 44, 72)
DECK: Color = (74, 80, 86)
DECK_EDGE: Color = (205, 208, 212)
SUPERSTRUCTURE: Color = (150, 140, 118)
HATCH: Color = (122, 113, 94)
HANGAR_FLOOR: Color = (92, 98, 106)
WALL: Color = (245, 245, 245)
TRACK: Color = (236, 200, 40)
RSD_BOX: Color = (90, 200, 235)
STOW: Color = (100, 225, 130)
AIRCRAFT_EDGE: Color = (245, 245, 250)
AIRCRAFT_FILL = (225, 228, 240, 70)
GEAR: Color = (200, 200, 205)
WHEEL: Color = (12, 12, 12)
TIRE_FORCE: Color = (255, 150, 40)
PROBE_FORCE: Color = (255, 70, 70)
CLAW: Color = (255, 230, 0)
PROBE: Color = (255, 255, 255)
LABEL: Color = (185, 192, 202)
PANEL_BG: Color = (24, 26, 32)
BACKING = (14, 16, 22, 175)
TEXT: Color = (226, 229, 236)
HEADING: Color = (125, 190, 255)
DIM: Color = (140, 146, 156)
WARN: Color = (255, 90, 80)
OK: Color = (110, 220, 130)
ARMED: Color = (255, 210, 70)


def ratio_color(ratio: float) -> Color:
    """Wheel edge colour from the side-force ratio |F_y| / (mu F_z): green, yellow, red at sliding."""
    r = min(max(float(ratio), 0.0), 1.0)
    if r < 0.5:
        return (int(110 + 290 * r), 220, int(130 - 160 * r))
    return (255, int(220 - 300 * (r - 0.5)), 50)


def nice_length(target: float) -> float:
    """The 1-2-5 series value nearest below `target` (scale bar lengths)."""
    if target <= 0:
        return 1.0
    base = 10.0 ** math.floor(math.log10(target))
    return max(m * base for m in (1.0, 2.0, 5.0) if m * base <= target)


def rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class View:
    """World (deck frame, m) to pixels on one surface: world point (cx, cy) at pixel (ox, oy)."""

    cx: float
    cy: float
    scale: float  # px/m
    ox: float
    oy: float

    @classmethod
    def fit(cls, xmin: float, xmax: float, ymin: float, ymax: float, w: int, h: int) -> View:
        scale = min(w / (xmax - xmin), h / (ymax - ymin))
        return cls(0.5 * (xmin + xmax), 0.5 * (ymin + ymax), scale, 0.5 * w, 0.5 * h)

    def pt(self, x: float, y: float) -> Point:
        return (round(self.ox + (x - self.cx) * self.scale), round(self.oy - (y - self.cy) * self.scale))

    def pts(self, xy: np.ndarray) -> list[Point]:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return [self.pt(x, y) for x, y in xy]

    def rect(self, x0: float, x1: float, y0: float, y1: float) -> pygame.Rect:
        (ax, ay), (bx, by) = self.pt(x0, y1), self.pt(x1, y0)
        return pygame.Rect(ax, ay, max(bx - ax, 1), max(by - ay, 1))



# ---------------------------------------------------------------- drawing primitives
def dashed_polyline(surf: pygame.Surface, color: Color, points: Sequence[Point], closed: bool = False,
                    dash: float = 7.0, gap: float = 5.0, width: int = 1) -> None:
    pts = [np.asarray(p, dtype=float) for p in points]
    if closed:
        pts.append(pts[0])
    phase = 0.0  # distance along the current dash+gap period, carried across vertices
    for a, b in pairwise(pts):
        seg = float(np.hypot(*(b - a)))
        if seg < 1e-9:
            continue
        u = (b - a) / seg
        s = 0.0
        while s < seg:
            if phase < dash:
                step = min(dash - phase, seg - s)
                p0, p1 = a + u * s, a + u * (s + step)
                pygame.draw.line(surf, color, p0.round(), p1.round(), width)
            else:
                step = min(dash + gap - phase, seg - s)
            s += step
            phase = (phase + step) % (dash + gap)


def arrow(surf: pygame.Surface, color: Color, start: Point, end: Point, width: int = 2,
          head: float = 9.0) -> None:
    """A line from start to end with a filled head at end; nothing when shorter than 2 px."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    if length < 2.0:
        return
    ux, uy = dx / length, dy / length
    h = min(head, 0.45 * length)
    base = (end[0] - ux * h, end[1] - uy * h)
    pygame.draw.line(surf, color, start, (round(base[0]), round(base[1])), width)
    half = 0.45 * h
    pygame.draw.polygon(surf, color, [end, (base[0] - uy * half, base[1] + ux * half),
                                      (base[0] + uy * half, base[1] - ux * half)])


def fill_alpha(surf: pygame.Surface, rgba: tuple[int, int, int, int], points: Sequence[Point]) -> None:
    """A translucent filled polygon (pygame.draw does not blend, so draw on a layer and blit it)."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    x0, y0 = min(xs), min(ys)
    layer = pygame.Surface((max(xs) - x0 + 1, max(ys) - y0 + 1), pygame.SRCALPHA)
    pygame.draw.polygon(layer, rgba, [(x - x0, y - y0) for x, y in points])
    surf.blit(layer, (x0, y0))


def hatch(surf: pygame.Surface, rect: pygame.Rect, color: Color, spacing: int = 8) -> None:
    """Diagonal hatching inside rect (solid structure)."""
    clip = surf.get_clip()
    surf.set_clip(rect.clip(clip))
    for k in range(-rect.h, rect.w, spacing):
        pygame.draw.line(surf, color, (rect.x + k, rect.bottom), (rect.x + k + rect.h, rect.y), 1)
    surf.set_clip(clip)


def fmt(value: float, spec: str) -> str:
    """Format without a negative zero ("-0.00")."""
    text = format(value, spec)
    return text.replace("-", " ") if float(text) == 0.0 else text


def wrap_degrees(angle: float) -> float:
    """An angle, rad, in degrees wrapped to [-180, 180) for display (a castor turned a full circle reads 0)."""
    deg = math.degrees(angle)
    return (deg + 180.0) % 360.0 - 180.0


def cg_symbol(surf: pygame.Surface, center: Point, r: int, dark: Color, light: Color) -> None:
    """The quartered circle that marks a centre of mass."""
    pygame.draw.circle(surf, light, center, r)
    pygame.draw.circle(surf, dark, center, r, draw_top_right=True, draw_bottom_left=True)
    pygame.draw.circle(surf, dark, center, r, 1)
