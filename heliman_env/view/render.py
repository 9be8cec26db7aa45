"""Top-down view of the flight deck, hangar and aircraft, in the spirit of the paper's Fig 15.

`TopDownRenderer.draw(plant, env_index)` returns an RGB uint8 frame (H, W, 3) drawn on an off-screen pygame
Surface, so it runs headless (SDL's dummy video driver) for `rgb_array`; `show(frame)` puts a frame in a
pygame window for `human`. Everything drawn is read from the plant (pose, claw, probe force, tire side
forces and loads, castor mode, float): the renderer derives no force.

Screen convention: deck x (toward the hangar) to the right, deck y (port) up, so the deck frame's
counter-clockwise angles are counter-clockwise on screen.

Layouts: the default fixed view shows the whole deck and hangar in a band across the top, with a text
panel and a close-up of the aircraft below; `follow=True` zooms the main view around the aircraft, with
the text and an overview map of the deck in a column on the right.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
try:
    import pygame
except ImportError as exc:  # pragma: no cover
    raise ImportError("rendering needs pygame: pip install 'heliman-gym[render]'") from exc

from ..model.geometry import OFF_DECK_OBSTACLES, obstacle_segments, outline_corners

if TYPE_CHECKING:
    from ..model.params import Aircraft, Deck
    from ..model.plant import Plant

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


TEXT_SIZES = (13, 12, 11, 10, 9)
"""Text panel font sizes, px, largest first: the panel takes the largest at which every line fits."""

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


class TopDownRenderer:
    """Top-down frames of one env of a `Plant` on its deck.

    Args:
        aircraft, deck: the geometry to draw (outline, gear, deck, hangar, stow pose, RSD travel).
        width, height: frame size, px.
        follow: zoom the main view around the aircraft (deck overview in a corner) instead of the
            fixed view of the whole deck and hangar (close-up of the aircraft in a corner).
        render_mode: "rgb_array" (headless: SDL's dummy video driver unless one is set) or "human"
            (`show` opens a window on the real display).
        force_scale: arrow length per force, m of deck per kN (tire side forces and probe force).
        follow_span: deck kept in view around the aircraft when following (smaller side of the view), m.
        closeup_span: the same for the close-up of the gear in the fixed layout, m.
        inset: draw the corner map (close-up or overview).
    """

    def __init__(self, aircraft: Aircraft, deck: Deck, width: int = 800, height: int = 600, *,
                 follow: bool = False, render_mode: str = "rgb_array", force_scale: float = 0.15,
                 follow_span: float = 17.0, closeup_span: float = 7.0, inset: bool = True) -> None:
        if render_mode not in ("rgb_array", "human"):
            raise ValueError(f"render_mode={render_mode!r}: allowed 'rgb_array' or 'human'")
        if width < 320 or height < 240:
            raise ValueError(f"frame {width}x{height} px: at least 320x240 needed")
        if render_mode == "rgb_array":
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        pygame.font.init()
        self.aircraft = aircraft
        self.deck = deck
        self.width, self.height = int(width), int(height)
        self.follow = bool(follow)
        self.render_mode = render_mode
        self.force_scale = float(force_scale)
        self.follow_span = float(follow_span)
        self.closeup_span = float(closeup_span)
        # Middle of the gear (main axle to tail axle), helicopter frame: the close-up's centre.
        gear = [aircraft.tire_position_in_helicopter_frame(t) for t in aircraft.tires]
        self._gear_centre = 0.5 * (np.min(gear, axis=0) + np.max(gear, axis=0))
        self._tire_names = tuple(t.name for t in aircraft.tires)
        self.inset = bool(inset)
        self._window: pygame.Surface | None = None
        self._surface = pygame.Surface((self.width, self.height))
        self._mono = pygame.font.match_font("dejavusansmono,liberationmono,notomono,couriernew,monospace")
        self._text_fonts: dict[int, tuple[pygame.font.Font, pygame.font.Font]] = {}
        self._font_small = pygame.font.Font(self._mono, 11)  # None when no mono font is found: pygame's own
        self._layout()
        self._background: pygame.Surface | None = None  # the fixed main view's static scene, cached
        self.label_boxes: list[pygame.Rect] = []  # the HUD's labels of the last frame (keys, scale bars), px
        self._hud = True

    # ---------------------------------------------------------------- layout
    def _world_bounds(self) -> tuple[float, float, float, float]:
        d = self.deck
        half = max(-d.deck_y[0], d.deck_y[1], 0.5 * d.hangar_width)
        return (min(d.deck_x[0], d.rsd_travel_x[0]) - 1.0, d.hangar_back_x + 1.5, -half - 1.6, half + 1.6)

    def _layout(self) -> None:
        w, h = self.width, self.height
        xmin, xmax, ymin, ymax = self._world_bounds()
        aspect = (ymax - ymin) / (xmax - xmin)
        if self.follow:
            panel_w = max(250, int(0.33 * w))
            self.main_rect = pygame.Rect(0, 0, w - panel_w, h)
            self.panel_rect = pygame.Rect(w - panel_w, 0, panel_w, h)
            iw = panel_w - 12
            ih = int(iw * aspect) + 4
            self.inset_rect = pygame.Rect(w - panel_w + 6, h - ih - 6, iw, ih)
            self.text_rect = pygame.Rect(self.panel_rect.x + 8, 6, panel_w - 12,
                                         (self.inset_rect.y if self.inset else h) - 12)
            self.columns = 1
        else:
            map_h = min(int(w * aspect), int(0.62 * h))
            self.main_rect = pygame.Rect(0, 0, w, map_h)
            self.panel_rect = pygame.Rect(0, map_h, w, h - map_h)
            iw = min(int(0.38 * w), self.panel_rect.h * 3 // 2)
            self.inset_rect = pygame.Rect(w - iw - 6, map_h + 6, iw, self.panel_rect.h - 12)
            right = self.inset_rect.x if self.inset else w
            self.text_rect = pygame.Rect(8, map_h + 6, right - 16, self.panel_rect.h - 10)
            self.columns = 2
        self._overview = View.fit(xmin, xmax, ymin, ymax, *self.main_rect.size)
        self._inset_overview = View.fit(xmin, xmax, ymin, ymax, *self.inset_rect.size)

    def _follow_view(self, rect: pygame.Rect, centre: np.ndarray, span: float) -> View:
        scale = min(rect.w, rect.h) / span
        return View(float(centre[0]), float(centre[1]), scale, 0.5 * rect.w, 0.5 * rect.h)

    # ---------------------------------------------------------------- static scene
    def _outline_points(self, x: float, y: float, heading: float) -> np.ndarray:
        return outline_corners(x, y, heading, self.aircraft)

    def _draw_scene(self, surf: pygame.Surface, view: View, labels: bool) -> None:
        """The deck, hangar and their names (world-anchored: a following view may cut them at its edge, so
        they are not among the HUD's label_boxes)."""
        self._hud = False
        try:
            self._draw_scene_items(surf, view, labels)
        finally:
            self._hud = True

    def _draw_scene_items(self, surf: pygame.Surface, view: View, labels: bool) -> None:
        d = self.deck
        s = view.scale
        surf.fill(SEA)
        wall_w = max(2, round(0.12 * s))
        # Flight deck with its edge.
        deck_rect = view.rect(d.deck_x[0], d.deck_x[1], d.deck_y[0], d.deck_y[1])
        pygame.draw.rect(surf, DECK, deck_rect)
        pygame.draw.rect(surf, DECK_EDGE, deck_rect, 1)
        # Superstructure from the hangar face to past the back wall, the hangar cut into it.
        hw, dw = 0.5 * d.hangar_width, 0.5 * d.hangar_door_width
        ylo, yhi = min(d.deck_y[0], -hw), max(d.deck_y[1], hw)
        structure = view.rect(d.hangar_door_x, d.hangar_back_x + 1.0, ylo, yhi)
        pygame.draw.rect(surf, SUPERSTRUCTURE, structure)
        hatch(surf, structure, HATCH, max(6, round(0.5 * s)))
        pygame.draw.rect(surf, HANGAR_FLOOR, view.rect(d.hangar_door_x, d.hangar_back_x, -hw, hw))
        # Walls: hangar face either side of the door (the door frame), side walls, back wall: the obstacles
        # of the clearance (geometry.obstacle_segments, after the three deck edges).
        dx, bx = d.hangar_door_x, d.hangar_back_x
        for x0, y0, x1, y1 in obstacle_segments(d)[OFF_DECK_OBSTACLES:]:
            pygame.draw.line(surf, WALL, view.pt(x0, y0), view.pt(x1, y1), wall_w)
        for sign in (1.0, -1.0):  # door jambs, marked so the frame reads as one
            pygame.draw.circle(surf, WARN, view.pt(dx, sign * dw), max(2, wall_w))
        # Track (deck centreline) from the aft deck edge into the hangar.
        pygame.draw.line(surf, TRACK, view.pt(d.deck_x[0], 0.0), view.pt(bx, 0.0), max(1, round(0.06 * s)))
        # RSD travel box and home position.
        tx, ty = d.rsd_travel_x, d.rsd_travel_y
        box = view.pts(np.array([[tx[0], ty[0]], [tx[1], ty[0]], [tx[1], ty[1]], [tx[0], ty[1]]]))
        dashed_polyline(surf, RSD_BOX, box, closed=True, dash=6, gap=4)
        home = view.pt(0.0, 0.0)
        pygame.draw.circle(surf, RSD_BOX, home, max(3, round(0.25 * s)), 1)
        # Stow target: the folded outline at the stow pose, dashed, with its heading tick.
        sx, sy, sh = d.stow_pose
        dashed_polyline(surf, STOW, view.pts(self._outline_points(sx, sy, sh)), closed=True, dash=8, gap=5,
                        width=2 if s > 12 else 1)
        pygame.draw.line(surf, STOW, view.pt(sx - 0.4, sy), view.pt(sx + 0.4, sy), 1)
        pygame.draw.line(surf, STOW, view.pt(sx, sy - 0.4), view.pt(sx, sy + 0.4), 1)
        if labels:
            self._label(surf, "FLIGHT DECK", view.pt(d.deck_x[0] + 0.4, d.deck_y[1] - 0.3), LABEL)
            self._label(surf, "HANGAR", view.pt(bx - 0.3, hw - 0.2), LABEL, anchor="topright")
            self._label(surf, "door", view.pt(dx + 0.25, -dw - 0.05), WARN, anchor="bottomleft")
            face = view.pt(dx - 0.25, d.deck_y[0] + 0.3)
            self._label(surf, "hangar face", face, LABEL, anchor="bottomright")
            self._label(surf, "stow", view.pt(sx + 0.5, sy - 0.2), STOW)
            self._label(surf, "RSD travel", view.pt(tx[1] - 0.2, ty[0] - 0.1), RSD_BOX, anchor="topright")
            self._label(surf, "track", view.pt(d.deck_x[0] + 0.4, 0.05), TRACK, anchor="bottomleft")

    def _label(self, surf: pygame.Surface, text: str, at: Point, color: Color, anchor: str = "topleft",
               font: pygame.font.Font | None = None) -> pygame.Rect:
        img = (font or self._font_small).render(text, True, color)
        rect = img.get_rect(**{anchor: at})
        surf.blit(img, rect)
        if self._hud:
            self.label_boxes.append(rect.move(surf.get_abs_offset()))
        return rect

    # ---------------------------------------------------------------- aircraft
    def _draw_aircraft(self, surf: pygame.Surface, view: View, plant: Plant, i: int,
                       force_scale: float | None) -> None:
        """Outline, gear, wheels, claw and probe; force arrows (m/kN) unless force_scale is None."""
        a = self.aircraft
        forces = force_scale is not None
        x, y, psi, gamma = (float(v) for v in plant.q[i])
        s = view.scale
        rot = rotation(psi)
        cm = np.array([x, y])

        def world(p_h: np.ndarray) -> np.ndarray:
            return cm + rot @ np.asarray(p_h, dtype=float)

        # Folded outline, nose chevron and centreline.
        outline = view.pts(self._outline_points(x, y, psi))
        fill_alpha(surf, AIRCRAFT_FILL, outline)
        pygame.draw.polygon(surf, AIRCRAFT_EDGE, outline, 2 if s > 10 else 1)
        nose, hw = a.outline_nose, 0.5 * a.outline_width
        chevron = [world([nose - 1.2, 0.55 * hw]), world([nose - 0.35, 0.0]), world([nose - 1.2, -0.55 * hw])]
        pygame.draw.lines(surf, AIRCRAFT_EDGE, False, view.pts(np.array(chevron)), 2 if s > 10 else 1)
        dashed_polyline(surf, DIM, view.pts(np.array([world([nose - 0.4, 0.0]),
                                                      world([nose - a.outline_length + 0.2, 0.0])])),
                        dash=5, gap=5)
        # Gear: main axle line and the castor arm from the pivot to the tail axle.
        tires = a.tires
        pos_h = [a.tire_position_in_helicopter_frame(t, gamma) for t in tires]
        pos = [world(p) for p in pos_h]
        mains = [p for t, p in zip(tires, pos) if not t.on_castor]
        tails = [p for t, p in zip(tires, pos) if t.on_castor]
        gear_w = max(1, round(0.08 * s))
        if len(mains) >= 2:
            pygame.draw.line(surf, GEAR, view.pt(*mains[0]), view.pt(*mains[-1]), gear_w)
        pivot = world(a.castor_pivot)
        if tails:
            axle = np.mean(tails, axis=0)
            pygame.draw.line(surf, GEAR, view.pt(*pivot), view.pt(*axle), gear_w + 1)
            if len(tails) >= 2:
                pygame.draw.line(surf, GEAR, view.pt(*tails[0]), view.pt(*tails[-1]), gear_w)
        pygame.draw.circle(surf, GEAR, view.pt(*pivot), max(2, round(0.12 * s)))
        # Wheels oriented with their heading, edged by side-force ratio; side-force arrows.
        ratio = plant.tire_side_force_ratio[i]
        fy = plant.tire_lateral_force[i]
        for k, (t, p) in enumerate(zip(tires, pos)):
            heading = psi + (gamma if t.on_castor else 0.0)
            r = max(t.tire.radius, 2.5 / s)
            w = max(0.5 * t.tire.width, 1.5 / s)
            corners = np.array([[r, w], [-r, w], [-r, -w], [r, -w]]) @ rotation(heading).T + p
            pts = view.pts(corners)
            pygame.draw.polygon(surf, WHEEL, pts)
            pygame.draw.polygon(surf, ratio_color(ratio[k]), pts, 1)
            if forces:
                lateral = np.array([-math.sin(heading), math.cos(heading)])
                tip = p + lateral * fy[k] * 1e-3 * force_scale
                arrow(surf, TIRE_FORCE, view.pt(*p), view.pt(*tip), 2, head=8.0)
        cg_symbol(surf, view.pt(x, y), max(3, round(0.22 * s)), (20, 20, 20), AIRCRAFT_EDGE)
        # Tail probe force (lateral, deck y) when it acts.
        ftp = float(plant.tail_probe_force[i])
        if forces and abs(ftp) > 1.0:
            tp = world(a.tail_probe_position)
            arrow(surf, PROBE_FORCE, view.pt(*tp), view.pt(tp[0], tp[1] + ftp * 1e-3 * force_scale), 2)
        # RSD claw (square with cross) and probe (dot), probe force on the helicopter.
        claw = plant.claw_position[i]
        probe = plant.probe_position[i]
        c = view.pt(*claw)
        half = max(4, round(0.3 * s))
        pygame.draw.rect(surf, CLAW, pygame.Rect(c[0] - half, c[1] - half, 2 * half, 2 * half), 2)
        pygame.draw.line(surf, CLAW, (c[0] - half, c[1]), (c[0] + half, c[1]), 1)
        pygame.draw.line(surf, CLAW, (c[0], c[1] - half), (c[0], c[1] + half), 1)
        pygame.draw.circle(surf, PROBE, view.pt(*probe), max(2, round(0.12 * s)))
        if forces:
            tip = probe + plant.probe_force[i] * 1e-3 * force_scale
            arrow(surf, PROBE_FORCE, view.pt(*probe), view.pt(*tip), 3, 11.0)

    # ---------------------------------------------------------------- legends
    def _scale_bar(self, surf: pygame.Surface, view: View, at: Point, force_scale: float, draw: bool = True) -> int:
        """Metre scale bar and force-arrow scale, left end at `at` (baseline); returns the right end (with
        `draw` False, only that)."""
        length_m = nice_length(0.16 * surf.get_width() / view.scale)
        px = length_m * view.scale
        x0, y0 = at
        m_text, kn = f"{length_m:g} m", nice_length(0.12 * surf.get_width() / (view.scale * force_scale))
        text_x = round(x0 + px + 6) + self._font_small.size(m_text)[0]
        fx0 = text_x + 18
        fx1 = round(fx0 + kn * force_scale * view.scale)
        if not draw:
            return fx1 + 6 + self._font_small.size(f"{kn:g} kN")[0]
        mantissa = round(length_m / 10.0 ** math.floor(math.log10(length_m)))
        n = {1: 2, 2: 4, 5: 5}.get(mantissa, 2)  # alternate black and white divisions
        for k in range(n):
            shade = TEXT if k % 2 == 0 else (60, 62, 68)
            seg = pygame.Rect(round(x0 + k * px / n), y0 - 5, round(px / n) + 1, 5)
            pygame.draw.rect(surf, shade, seg)
        pygame.draw.rect(surf, TEXT, pygame.Rect(x0, y0 - 5, round(px) + 1, 5), 1)
        self._label(surf, m_text, (round(x0 + px + 6), y0 + 1), TEXT, anchor="bottomleft")
        arrow(surf, TEXT, (fx0, y0 - 3), (fx1, y0 - 3), 2, 8.0)
        return self._label(surf, f"{kn:g} kN", (fx1 + 6, y0 + 1), TEXT, anchor="bottomleft").right

    @staticmethod
    def _strip(surf: pygame.Surface, height: int) -> list[Point]:
        w, h = surf.get_size()
        return [(0, h - height), (w - 1, h - height), (w - 1, h - 1), (0, h - 1)]

    LEGEND = (("claw", CLAW, "box"), ("probe force", PROBE_FORCE, "arrow"), ("tire side force", TIRE_FORCE, "arrow"),
              ("stow", STOW, "dash"), ("RSD travel", RSD_BOX, "dash"))
    LEGEND_ROW = 18  # px between legend rows

    def _legend_rows(self, first_x: int, next_x: int, right: int) -> list[list[tuple[int, str, Color, str]]]:
        """The key's items placed in rows: the first from `first_x`, the next ones (above it) from `next_x`,
        each row ending before `right`: (x of the symbol, name, colour, kind)."""
        rows: list[list[tuple[int, str, Color, str]]] = [[]]
        x = first_x
        for name, color, kind in self.LEGEND:
            width = (13 if kind == "box" else 24) + self._font_small.size(name)[0]
            if rows[-1] and x + width > right:
                rows.append([])
                x = next_x
            rows[-1].append((x, name, color, kind))
            x += width + 12
        return rows

    def _legend(self, surf: pygame.Surface, rows: list[list[tuple[int, str, Color, str]]], y: int) -> None:
        """The symbol key, its first row's baseline at `y`, further rows above it."""
        for r, row in enumerate(rows):
            base = y - r * self.LEGEND_ROW
            mid = base - 5
            for x, name, color, kind in row:
                if kind == "box":
                    pygame.draw.rect(surf, color, pygame.Rect(x, mid - 4, 9, 9), 2)
                    x += 13
                elif kind == "arrow":
                    arrow(surf, color, (x, mid), (x + 20, mid), 2, 7.0)
                    x += 24
                else:
                    dashed_polyline(surf, color, [(x, mid), (x + 20, mid)], dash=5, gap=3, width=2)
                    x += 24
                self._label(surf, name, (x, base + 1), LABEL, anchor="bottomleft")

    def _axes(self, surf: pygame.Surface, at: Point) -> None:
        """Deck-frame axes: x toward the hangar, y to port."""
        x0, y0 = at
        arrow(surf, LABEL, (x0, y0), (x0 + 28, y0), 2, 7.0)
        arrow(surf, LABEL, (x0, y0), (x0, y0 - 28), 2, 7.0)
        self._label(surf, "x", (x0 + 31, y0), LABEL, anchor="midleft")
        self._label(surf, "y (port)", (x0 + 4, y0 - 30), LABEL, anchor="midleft")

    # ---------------------------------------------------------------- text panel
    def _text_blocks(self, plant: Plant, i: int, extra_lines: Sequence[str]) -> list[list[tuple[str, Color]]]:
        a = self.aircraft
        x, y, psi, gamma = (float(v) for v in plant.q[i])
        xd, yd, psid, _ = (float(v) for v in plant.qd[i])
        mode = int(plant.castor_mode[i])
        if mode <= 0:
            mode_text, mode_color = "free", TEXT
        else:
            lock = math.degrees(a.lock_angles[mode - 1]) if mode - 1 < len(a.lock_angles) else float("nan")
            if bool(plant.castor_locked[i]):
                mode_text, mode_color = f"locked at {lock:.0f} deg", OK
            else:
                mode_text, mode_color = f"armed (lock {lock:.0f} deg)", ARMED
        f = plant.probe_force[i]
        fh = plant.probe_force_helicopter[i]
        claw = plant.claw_position[i]
        floating = bool(plant.float_engaged[i])
        state = [
            (f"HeliMan  env {i}", HEADING),
            (f"time      {fmt(float(plant.time[i]), '8.2f')} s", TEXT),
            (f"x         {fmt(x, '8.3f')} m", TEXT),
            (f"y         {fmt(y, '8.3f')} m", TEXT),
            (f"heading   {fmt(wrap_degrees(psi), '8.2f')} deg", TEXT),
            (f"speed     {fmt(math.hypot(xd, yd), '8.3f')} m/s", TEXT),
            (f"yaw rate  {fmt(math.degrees(psid), '8.2f')} deg/s", TEXT),
            (f"castor    {fmt(wrap_degrees(gamma), '8.2f')} deg", TEXT),
            (f"  mode    {mode_text}", mode_color),
            (f"float     {'on' if floating else 'off'}", ARMED if floating else TEXT),
            (f"claw     {fmt(claw[0], '6.2f')},{fmt(claw[1], '6.2f')} m", CLAW),
            (f"probe |F| {fmt(math.hypot(*f) * 1e-3, '8.2f')} kN", PROBE_FORCE),
            (f"  heli x  {fmt(fh[0] * 1e-3, '8.2f')} kN (fwd)", TEXT),
            (f"  heli y  {fmt(fh[1] * 1e-3, '8.2f')} kN (port)", TEXT),
        ]
        flags = [name for name, on in (("RSD FORCE LIMIT", plant.force_limited[i]),
                                       ("TRAVEL LIMIT", plant.travel_limit_hit[i]),
                                       ("LOCK OVERLOAD", plant.lock_overload[i])) if bool(on)]
        if flags:
            state.append(("  ".join(flags), WARN))
        tires: list[tuple[str, Color]] = [("tire        Fz    Fy  ratio", HEADING),
                                          ("            kN    kN", DIM)]
        fz, fy = plant.tire_normal_load[i] * 1e-3, plant.tire_lateral_force[i] * 1e-3
        ratio, sliding = plant.tire_side_force_ratio[i], plant.tire_sliding[i]
        for k, name in enumerate(plant.tire_names):
            tag = " SLIDE" if bool(sliding[k]) else ""
            line = f"{name[:10]:<10}{fmt(fz[k], '6.1f')}{fmt(fy[k], '6.1f')}{fmt(ratio[k], '6.2f')}{tag}"
            tires.append((line, ratio_color(ratio[k])))
        blocks = [state, tires]
        if extra_lines:
            blocks.append([(str(line), TEXT) for line in extra_lines])
        return blocks

    def _fonts(self, size: int) -> tuple[pygame.font.Font, pygame.font.Font]:
        """The text panel's regular and bold (headings) fonts at `size` px (cached)."""
        if size not in self._text_fonts:
            bold = pygame.font.Font(self._mono, size + 1)
            bold.set_bold(True)
            self._text_fonts[size] = (pygame.font.Font(self._mono, size), bold)
        return self._text_fonts[size]

    @staticmethod
    def _wrap(text: str, font: pygame.font.Font, width: int) -> list[str]:
        """Free text broken at spaces and slashes into lines no wider than `width` px (continuations
        indented); a word wider than that stays whole (and does not fit)."""
        words = [w for w in text.replace("/", "/\0").replace(" ", " \0").split("\0") if w]
        lines, line = [], ""
        for word in words:
            if line and font.size(line + word)[0] > width:
                lines.append(line.rstrip())
                line = "  " + word.lstrip()
            else:
                line += word
        return [*lines, line.rstrip()]

    def _flow(self, blocks: list[list[tuple[str, Color]]], size: int, clip: bool
              ) -> list[tuple[pygame.Rect, str, Color, pygame.font.Font]] | None:
        """Lines placed top-down in columns of text_rect at font `size`: a block goes to the next column if
        it does not fit in what is left of this one (and a block taller than a column is split); the free
        text lines after the two tables are wrapped to the column. None if a line is wider than its column
        or the lines overflow the last column, unless `clip`."""
        area = self.text_rect
        regular, bold = self._fonts(size)
        line_h = regular.get_linesize() + 1
        col_w = area.w // self.columns
        col, y = 0, area.y
        placed = []
        for k, block in enumerate(blocks):
            if k >= 2:  # free text (the caller's extra lines)
                block = [(part, color) for text, color in block for part in self._wrap(text, regular, col_w - 6)]
            need = len(block) * line_h
            if y > area.y and y + need > area.bottom and need <= area.h and col + 1 < self.columns:
                col, y = col + 1, area.y
            for text, color in block:
                if y + line_h > area.bottom:
                    if col + 1 < self.columns:
                        col, y = col + 1, area.y
                    elif not clip:
                        return None
                font = bold if color == HEADING else regular
                w, h = font.size(text)
                if w > col_w - 6 and not clip:
                    return None
                placed.append((pygame.Rect(area.x + col * col_w, y, min(w, col_w - 6), h), text, color, font))
                y += line_h
            y += line_h // 2
        return placed

    def text_layout(self, blocks: list[list[tuple[str, Color]]]
                    ) -> list[tuple[pygame.Rect, str, Color, pygame.font.Font]]:
        """Where each line of the text panel goes: (box, text, colour, font) at the largest of TEXT_SIZES
        at which every line fits inside text_rect, whole; at the smallest, clipped, if none does."""
        for size in TEXT_SIZES:
            placed = self._flow(blocks, size, clip=False)
            if placed is not None:
                return placed
        return self._flow(blocks, TEXT_SIZES[-1], clip=True) or []

    def text_boxes(self, plant: Plant, env_index: int = 0, extra_lines: Sequence[str] = ()) -> list[pygame.Rect]:
        """The boxes of the text panel's lines for env `env_index` (what `draw` writes), px."""
        return [rect for rect, *_ in self.text_layout(self._text_blocks(plant, int(env_index), list(extra_lines)))]

    def _draw_text(self, surf: pygame.Surface, blocks: list[list[tuple[str, Color]]]) -> None:
        """The text panel's lines where text_layout puts them (clipped to text_rect only as a last resort)."""
        surf.set_clip(self.text_rect)
        for rect, text, color, font in self.text_layout(blocks):
            img = font.render(text, True, color)
            surf.blit(img, rect.topleft, area=pygame.Rect(0, 0, rect.w, img.get_height()))
        surf.set_clip(None)

    # ---------------------------------------------------------------- public API
    def draw(self, plant: Plant, env_index: int = 0, extra_lines: list[str] | None = None) -> np.ndarray:
        """The frame of env `env_index`: RGB uint8, shape (height, width, 3)."""
        if not 0 <= env_index < plant.num_envs:
            raise IndexError(f"env_index={env_index}: plant has {plant.num_envs} envs")
        if tuple(plant.tire_names) != self._tire_names:
            raise ValueError(f"plant tires {plant.tire_names} differ from the renderer's aircraft's "
                             f"{self._tire_names}")
        i = int(env_index)
        surf = self._surface
        surf.fill(PANEL_BG)
        self.label_boxes: list[pygame.Rect] = []  # every label drawn on the frame, px (the text panel apart)
        cm = plant.q[i, :2]
        main = surf.subsurface(self.main_rect)
        if self.follow:
            view = self._follow_view(self.main_rect, cm, self.follow_span)
            self._draw_scene(main, view, labels=True)
        else:
            view = self._overview
            if self._background is None:
                self._background = pygame.Surface(self.main_rect.size)
                self._draw_scene(self._background, view, labels=True)
            main.blit(self._background, (0, 0))
        self._draw_aircraft(main, view, plant, i, self.force_scale)
        bottom = self.main_rect.h - 7
        # the scale bar, then the key: on the same row in the fixed layout, on the rows above when following
        right = self._scale_bar(main, view, (10, bottom), self.force_scale, draw=False)
        if self.follow:
            rows = self._legend_rows(10, 10, self.main_rect.w - 6)
            legend_y, n_rows = bottom - self.LEGEND_ROW, 1 + len(rows)
        else:
            rows = self._legend_rows(right + 30, 10, self.main_rect.w - 6)
            legend_y, n_rows = bottom, len(rows)
        fill_alpha(main, BACKING, self._strip(main, 22 + self.LEGEND_ROW * (n_rows - 1)))  # dark backing
        self._scale_bar(main, view, (10, bottom), self.force_scale)
        self._legend(main, rows, legend_y)
        self._axes(main, (self.main_rect.w - 80, 40))
        if self.inset:
            inset = surf.subsurface(self.inset_rect)
            if self.follow:  # overview of the deck
                iv = self._inset_overview
                self._draw_scene(inset, iv, labels=False)
                self._draw_aircraft(inset, iv, plant, i, None)
                caption = "deck overview"
            else:  # close-up of the gear, probe and claw
                centre = cm + rotation(float(plant.q[i, 2])) @ self._gear_centre
                iv = self._follow_view(self.inset_rect, centre, self.closeup_span)
                self._draw_scene(inset, iv, labels=False)
                closeup_scale = self.force_scale * self._overview.scale / iv.scale  # same px/kN as main
                self._draw_aircraft(inset, iv, plant, i, closeup_scale)
                fill_alpha(inset, BACKING, self._strip(inset, 20))
                self._scale_bar(inset, iv, (6, self.inset_rect.h - 6), closeup_scale)
                caption = "close-up: gear and probe"
            pygame.draw.rect(surf, DIM, self.inset_rect.inflate(2, 2), 1)
            box = self._font_small.size(caption)
            fill_alpha(inset, BACKING, [(0, 0), (box[0] + 10, 0), (box[0] + 10, box[1] + 5), (0, box[1] + 5)])
            self._label(inset, caption, (5, 3), LABEL)
        if not self.follow:
            pygame.draw.line(surf, DIM, (0, self.main_rect.bottom), (self.width, self.main_rect.bottom), 1)
        self._draw_text(surf, self._text_blocks(plant, i, extra_lines or []))
        return np.ascontiguousarray(pygame.surfarray.array3d(surf).transpose(1, 0, 2))

    def show(self, frame: np.ndarray) -> None:
        """Put a frame in the window (opened on first call); pacing is the caller's (render_fps)."""
        frame = np.asarray(frame, dtype=np.uint8)
        # pygame has one display per process: (re)open it if it is not ours any more (another renderer
        # closed it, or took it over).
        if self._window is None or not pygame.display.get_init() or pygame.display.get_surface() is not self._window:
            pygame.display.init()
            self._window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption("HeliMan")
        pygame.surfarray.blit_array(self._window, frame.transpose(1, 0, 2))
        pygame.event.pump()
        pygame.display.flip()

    def close(self) -> None:
        """Close the window, if open and still ours (the display is shared by every renderer in a process)."""
        if self._window is not None:
            if pygame.display.get_init() and pygame.display.get_surface() is self._window:
                pygame.display.quit()
            self._window = None


def _example(path: str = "docs/img/render_example.png") -> None:
    """Write an example frame: yawed 15 deg, castor locked, RSD pushing it forward and to starboard."""
    from ..model import Plant, load_aircraft, load_deck

    aircraft, deck = load_aircraft("sh60b"), load_deck("frigate")
    plant = Plant(aircraft, deck, num_envs=1)
    plant.reset(x=0.3, y=0.8, heading=math.radians(-15.0), castor_angle=0.0, castor_mode=1)
    plant.set_rsd_velocity(0.10, -0.05)
    plant.step(150)
    renderer = TopDownRenderer(aircraft, deck)
    frame = renderer.draw(plant, extra_lines=["example: yawed, castor locked", "RSD cmd 0.10, -0.05 m/s"])
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    pygame.image.save(pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), path)


if __name__ == "__main__":
    _example()
