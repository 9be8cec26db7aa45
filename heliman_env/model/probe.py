"""RSD and probe model, paper section II.A.4, Eqs (32)-(36), and the float of Eqs (40)-(41).

The probe force on the helicopter comes from a bilinear spring and a damper between the RSD claw and the
probe, both in the deck frame. Corrected Eq (35): in direction xi the effective value of a property given
as (value_x, value_y) is the stiffness-ellipse radius value_x value_y / sqrt(value_y^2 cos^2 xi +
value_x^2 sin^2 xi); it is used for the soft and the large stiffness, the clearance and the damping.
The direction is atan2 (the printed arctan loses the quadrant). Float uses the continuous form
R_RSD,y' = R_P,y' - (R_RSD,y - R_P,y) / tau_float (the printed per-step lag fraction depends on the step).
"""

from __future__ import annotations

import math

from ._jit import jit


@jit
def ellipse_radius(value_x, value_y, direction):
    """Value of an x/y property in direction xi (rad) on its ellipse, Eq (35) corrected."""
    return ellipse_radius_along(value_x, value_y, math.cos(direction), math.sin(direction))


@jit
def ellipse_radius_along(value_x, value_y, cos_xi, sin_xi):
    """Eq (35) corrected for the direction given by its cosine and sine (no trigonometry in the hot path):
    value_x value_y / sqrt(value_y^2 cos^2 xi + value_x^2 sin^2 xi)."""
    if value_x == value_y:
        return value_x
    return value_x * value_y / math.sqrt(value_y * value_y * cos_xi * cos_xi + value_x * value_x * sin_xi * sin_xi)


@jit
def bilinear_spring_magnitude(deflection, soft_stiffness, clearance, stiffness):
    """Probe spring force magnitude |F_s|, N, for deflection magnitude |R_RSD/P|, m, Eq (32)."""
    if deflection <= clearance:
        return deflection * soft_stiffness
    return clearance * soft_stiffness + (deflection - clearance) * stiffness


@jit
def bilinear_spring_deflection(force, soft_stiffness, clearance, stiffness):
    """Inverse of Eq (32): the deflection, m, at which the spring force magnitude equals `force`, N."""
    knee = clearance * soft_stiffness
    if force <= knee:
        return force / soft_stiffness
    return clearance + (force - knee) / stiffness


@jit
def bilinear_spring_energy(deflection, soft_stiffness, clearance, stiffness):
    """Potential energy of the isotropic bilinear spring of Eq (32), J (for the energy invariants)."""
    if deflection <= clearance:
        return 0.5 * soft_stiffness * deflection * deflection
    extra = deflection - clearance
    knee = soft_stiffness * clearance
    return 0.5 * knee * clearance + knee * extra + 0.5 * stiffness * extra**2


@jit
def spring_force(dx, dy, soft_x, soft_y, clearance_x, clearance_y, stiff_x, stiff_y):
    """Probe spring force F_s on the helicopter, deck frame, N, for deflection (dx, dy) = R_RSD - R_P,
    Eqs (32)-(35): magnitude from the bilinear law with ellipse values in direction xi = atan2(dy, dx)."""
    magnitude = math.hypot(dx, dy)
    if magnitude == 0.0:
        return 0.0, 0.0, 0.0
    c = dx / magnitude  # direction xi = atan2(dy, dx) by its cosine and sine
    s = dy / magnitude
    force = bilinear_spring_magnitude(
        magnitude,
        ellipse_radius_along(soft_x, soft_y, c, s),
        ellipse_radius_along(clearance_x, clearance_y, c, s),
        ellipse_radius_along(stiff_x, stiff_y, c, s),
    )
    return force * dx / magnitude, force * dy / magnitude, force


@jit
def damping_force(dvx, dvy, damping_x, damping_y):
    """Probe damping force F_c on the helicopter, deck frame, N, for the claw-minus-probe velocity
    (dvx, dvy): C_eff(xi_c) times the relative velocity, xi_c its direction (Eq 35 applied to damping)."""
    speed = math.hypot(dvx, dvy)
    if speed == 0.0:
        return 0.0, 0.0
    c = ellipse_radius_along(damping_x, damping_y, dvx / speed, dvy / speed)
    return c * dvx, c * dvy


@jit
def float_rate(claw_y, probe_y, probe_velocity_y, time_constant):
    """Lateral claw velocity with float engaged, m/s, Eqs (40)-(41) in continuous form:
    R_RSD,y' = R_P,y' - (R_RSD,y - R_P,y) / tau_float."""
    return probe_velocity_y - (claw_y - probe_y) / time_constant


@jit
def rate_limited_acceleration(velocity, command, max_acceleration, dt):
    """Claw acceleration, m/s^2, over a step dt that moves `velocity` toward `command` as fast as allowed."""
    a = (command - velocity) / dt
    return min(max(a, -max_acceleration), max_acceleration)


@jit
def tail_probe_force(lateral_offset, lateral_velocity, stiffness, damping):
    """Lateral force of a tail probe engaged in the deck track, N (deck y): -(k y + c y')."""
    return -(stiffness * lateral_offset + damping * lateral_velocity)
