"""Aerodynamic drag, paper section II.A.5, Eqs (37)-(39).

A_e is a drag area (C_D A, m^2). The air velocity relative to the aircraft is the apparent wind over the
deck (true wind minus ship velocity, both in the deck frame) minus the aircraft's own velocity over the
deck; the paper neglects the last term (under 0.25 m/s against winds of 10 m/s and more), keeping it makes
drag strictly dissipative at no cost. The forces act at the two centres of pressure.
"""

from __future__ import annotations

from ._jit import jit


@jit
def drag_force(relative_air_velocity, air_density, drag_area):
    """Drag force component, N, along one helicopter axis, Eq (38)/(39): 0.5 rho V |V| A_e."""
    return 0.5 * air_density * relative_air_velocity * abs(relative_air_velocity) * drag_area
