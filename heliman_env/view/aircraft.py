"""The aircraft in the top-down view (view/render.py): its folded outline, gear and wheels, the RSD claw and
probe, and the force arrows (tire side forces, probe and tail probe forces), all read from the plant."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.geometry import outline_corners
from .draw import (
    AIRCRAFT_EDGE,
    AIRCRAFT_FILL,
    CLAW,
    DIM,
    GEAR,
    PROBE,
    PROBE_FORCE,
    TIRE_FORCE,
    WHEEL,
    View,
    arrow,
    cg_symbol,
    dashed_polyline,
    fill_alpha,
    pygame,
    ratio_color,
    rotation,
)

if TYPE_CHECKING:
    from ..model.params import Aircraft
    from ..model.plant import Plant


def draw_aircraft(surf: pygame.Surface, view: View, aircraft: Aircraft, plant: Plant, i: int,
                  force_scale: float | None) -> None:
    """Env `i` of the plant on `surf` through `view`: the aircraft's outline, gear, wheels (edged by their
    side-force ratio), claw and probe; force arrows (m of deck per kN) unless force_scale is None."""
    a = aircraft
    forces = force_scale is not None
    x, y, psi, gamma = (float(v) for v in plant.q[i])
    s = view.scale
    rot = rotation(psi)
    cm = np.array([x, y])

    def world(p_h: np.ndarray) -> np.ndarray:
        return cm + rot @ np.asarray(p_h, dtype=float)

    # Folded outline, nose chevron and centreline.
    outline = view.pts(outline_corners(x, y, psi, a))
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
