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

This module lays the frame out and holds the window; view/draw.py has the palette and the drawing
primitives, view/aircraft.py draws the aircraft, view/panel.py the text panel.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..model.geometry import OFF_DECK_OBSTACLES, obstacle_segments, outline_corners
from .aircraft import draw_aircraft
from .draw import (
    BACKING,
    CLAW,
    DECK,
    DECK_EDGE,
    DIM,
    HANGAR_FLOOR,
    HATCH,
    LABEL,
    PANEL_BG,
    PROBE_FORCE,
    RSD_BOX,
    SEA,
    STOW,
    SUPERSTRUCTURE,
    TEXT,
    TIRE_FORCE,
    TRACK,
    WALL,
    WARN,
    Color,
    Point,
    View,
    arrow,
    dashed_polyline,
    fill_alpha,
    hatch,
    nice_length,
    pygame,
    rotation,
)
from .panel import TextPanel, text_blocks

if TYPE_CHECKING:
    from ..model.params import Aircraft, Deck
    from ..model.plant import Plant


class TopDownRenderer:
    """Top-down frames of one env of a `Plant` on its deck.

    Args:
        aircraft: the aircraft to draw (outline, gear, stow pose).
        deck: the deck to draw (deck, hangar, RSD travel).
        width: frame width, px.
        height: frame height, px.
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
        self._font_small = pygame.font.Font(self._mono, 11)  # None when no mono font is found: pygame's own
        self._layout()
        self._panel = TextPanel(self.text_rect, self.columns, self._mono)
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
    def _draw_scene(self, surf: pygame.Surface, view: View, labels: bool) -> None:
        """The deck, hangar and their names (world-anchored: a following view may cut them at its edge, so
        they are not among the HUD's label_boxes)."""
        self._hud = False
        if labels:
            self.scene_labels: list[tuple[str, pygame.Rect]] = []  # (name, box in the scene surface's px)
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
        dashed_polyline(surf, STOW, view.pts(outline_corners(sx, sy, sh, self.aircraft)), closed=True, dash=8, gap=5,
                        width=2 if s > 12 else 1)
        pygame.draw.line(surf, STOW, view.pt(sx - 0.4, sy), view.pt(sx + 0.4, sy), 1)
        pygame.draw.line(surf, STOW, view.pt(sx, sy - 0.4), view.pt(sx, sy + 0.4), 1)
        if labels:
            self._label(surf, "FLIGHT DECK", view.pt(d.deck_x[0] + 0.4, d.deck_y[1] - 0.3), LABEL)
            self._label(surf, "HANGAR", view.pt(bx - 0.3, hw - 0.2), LABEL, anchor="topright")
            self._label(surf, "door", view.pt(dx + 0.25, -dw - 0.05), WARN, anchor="bottomleft")
            # at the face's port end: its starboard end lies under the legend strip of the fixed layout
            face = view.pt(dx - 0.25, d.deck_y[1] - 0.3)
            self._label(surf, "hangar face", face, LABEL, anchor="topright")
            # the stow outline and the RSD travel box are named by the legend (LEGEND), not again here
            self._label(surf, "track", view.pt(d.deck_x[0] + 0.4, 0.05), TRACK, anchor="bottomleft")

    def _label(self, surf: pygame.Surface, text: str, at: Point, color: Color, anchor: str = "topleft",
               font: pygame.font.Font | None = None) -> pygame.Rect:
        img = (font or self._font_small).render(text, True, color)
        rect = img.get_rect(**{anchor: at})
        surf.blit(img, rect)
        if self._hud:
            self.label_boxes.append(rect.move(surf.get_abs_offset()))
        else:
            self.scene_labels.append((text, rect))
        return rect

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
        return text_blocks(self.aircraft, plant, i, extra_lines)

    def text_layout(self, blocks: list[list[tuple[str, Color]]]
                    ) -> list[tuple[pygame.Rect, str, Color, pygame.font.Font]]:
        """Where each line of the text panel goes: (box, text, colour, font) at the largest of TEXT_SIZES
        (view/panel.py) at which every line fits inside text_rect, whole; at the smallest, clipped, if none
        does."""
        return self._panel.layout(blocks)

    def text_boxes(self, plant: Plant, env_index: int = 0, extra_lines: Sequence[str] = ()) -> list[pygame.Rect]:
        """The boxes of the text panel's lines for env `env_index` (what `draw` writes), px."""
        return [rect for rect, *_ in self.text_layout(self._text_blocks(plant, int(env_index), list(extra_lines)))]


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
        draw_aircraft(main, view, self.aircraft, plant, i, self.force_scale)
        bottom = self.main_rect.h - 7
        # the scale bar, then the key: on the same row in the fixed layout, on the rows above when following
        right = self._scale_bar(main, view, (10, bottom), self.force_scale, draw=False)
        if self.follow:
            rows = self._legend_rows(10, 10, self.main_rect.w - 6)
            legend_y, n_rows = bottom - self.LEGEND_ROW, 1 + len(rows)
        else:
            rows = self._legend_rows(right + 30, 10, self.main_rect.w - 6)
            legend_y, n_rows = bottom, len(rows)
        strip_h = 22 + self.LEGEND_ROW * (n_rows - 1)
        self.legend_strip = pygame.Rect(0, self.main_rect.h - strip_h, self.main_rect.w, strip_h)  # main view px
        fill_alpha(main, BACKING, self._strip(main, strip_h))  # dark backing
        self._scale_bar(main, view, (10, bottom), self.force_scale)
        self._legend(main, rows, legend_y)
        self._axes(main, (self.main_rect.w - 80, 40))
        if self.inset:
            inset = surf.subsurface(self.inset_rect)
            if self.follow:  # overview of the deck
                iv = self._inset_overview
                self._draw_scene(inset, iv, labels=False)
                draw_aircraft(inset, iv, self.aircraft, plant, i, None)
                caption = "deck overview"
            else:  # close-up of the gear, probe and claw
                centre = cm + rotation(float(plant.q[i, 2])) @ self._gear_centre
                iv = self._follow_view(self.inset_rect, centre, self.closeup_span)
                self._draw_scene(inset, iv, labels=False)
                closeup_scale = self.force_scale * self._overview.scale / iv.scale  # same px/kN as main
                draw_aircraft(inset, iv, self.aircraft, plant, i, closeup_scale)
                fill_alpha(inset, BACKING, self._strip(inset, 20))
                self._scale_bar(inset, iv, (6, self.inset_rect.h - 6), closeup_scale)
                caption = "close-up: gear and probe"
            pygame.draw.rect(surf, DIM, self.inset_rect.inflate(2, 2), 1)
            box = self._font_small.size(caption)
            fill_alpha(inset, BACKING, [(0, 0), (box[0] + 10, 0), (box[0] + 10, box[1] + 5), (0, box[1] + 5)])
            self._label(inset, caption, (5, 3), LABEL)
        if not self.follow:
            pygame.draw.line(surf, DIM, (0, self.main_rect.bottom), (self.width, self.main_rect.bottom), 1)
        self._panel.draw(surf, self._text_blocks(plant, i, extra_lines or []))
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
