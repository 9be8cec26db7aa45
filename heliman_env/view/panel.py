"""The text panel of the top-down view (view/render.py): the lines it shows for an env (pose, speeds, castor,
float, claw, probe force, limit flags, the tires' loads and side forces, the caller's extra lines) and
their layout in columns at the largest font size at which every line fits."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from .draw import ARMED, CLAW, DIM, HEADING, OK, PROBE_FORCE, TEXT, WARN, Color, fmt, pygame, ratio_color, wrap_degrees

if TYPE_CHECKING:
    from ..model.params import Aircraft
    from ..model.plant import Plant

TEXT_SIZES = (13, 12, 11, 10, 9)
"""Text panel font sizes, px, largest first: the panel takes the largest at which every line fits."""


def text_blocks(aircraft: Aircraft, plant: Plant, i: int, extra_lines: Sequence[str]) -> list[list[tuple[str, Color]]]:
    """The text panel's lines of env `i`, in blocks (its state, its tires' table, `extra_lines`), each
    line with its colour."""
    a = aircraft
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
        (f"castor    {fmt(wrap_degrees(gamma), '8.2f')} deg (0 trailing)", TEXT),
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


class TextPanel:
    """Lines of text placed in `columns` columns of `rect` (px) in the monospace font at `font_path` (None:
    pygame's own)."""

    def __init__(self, rect: pygame.Rect, columns: int, font_path: str | None) -> None:
        self.rect = rect
        self.columns = columns
        self.font_path = font_path
        self._cache: dict[int, tuple[pygame.font.Font, pygame.font.Font]] = {}

    def fonts(self, size: int) -> tuple[pygame.font.Font, pygame.font.Font]:
        """The text panel's regular and bold (headings) fonts at `size` px (cached)."""
        if size not in self._cache:
            bold = pygame.font.Font(self.font_path, size + 1)
            bold.set_bold(True)
            self._cache[size] = (pygame.font.Font(self.font_path, size), bold)
        return self._cache[size]

    @staticmethod
    def wrap(text: str, font: pygame.font.Font, width: int) -> list[str]:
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

    def flow(self, blocks: list[list[tuple[str, Color]]], size: int, clip: bool
             ) -> list[tuple[pygame.Rect, str, Color, pygame.font.Font]] | None:
        """Lines placed top-down in columns of the panel's rect at font `size`: a block goes to the next column
        if it does not fit in what is left of this one (and a block taller than a column is split); the free
        text lines after the two tables are wrapped to the column. None if a line is wider than its column
        or the lines overflow the last column, unless `clip`."""
        area = self.rect
        regular, bold = self.fonts(size)
        line_h = regular.get_linesize() + 1
        col_w = area.w // self.columns
        col, y = 0, area.y
        placed = []
        for k, block in enumerate(blocks):
            if k >= 2:  # free text (the caller's extra lines)
                block = [(part, color) for text, color in block for part in self.wrap(text, regular, col_w - 6)]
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

    def layout(self, blocks: list[list[tuple[str, Color]]]
               ) -> list[tuple[pygame.Rect, str, Color, pygame.font.Font]]:
        """Where each line of the text panel goes: (box, text, colour, font) at the largest of TEXT_SIZES
        at which every line fits inside the panel's rect, whole; at the smallest, clipped, if none does."""
        for size in TEXT_SIZES:
            placed = self.flow(blocks, size, clip=False)
            if placed is not None:
                return placed
        return self.flow(blocks, TEXT_SIZES[-1], clip=True) or []

    def draw(self, surf: pygame.Surface, blocks: list[list[tuple[str, Color]]]) -> None:
        """The lines where `layout` puts them (clipped to the panel's rect only as a last resort)."""
        surf.set_clip(self.rect)
        for rect, text, color, font in self.layout(blocks):
            img = font.render(text, True, color)
            surf.blit(img, rect.topleft, area=pygame.Rect(0, 0, rect.w, img.get_height()))
        surf.set_clip(None)
