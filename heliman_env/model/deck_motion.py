"""Deck motion (beyond the paper, off in its validation cases): ship roll and pitch.

Roll phi is about the deck x axis (positive: port side up), pitch theta about the deck y axis (positive:
bow, i.e. the hangar end, down). Each is a sum of up to three sinusoids (a sea-state spectrum sampled by
the caller). Gravity expressed in the deck frame gives an in-plane component that acts on both bodies, and
the normal component; tire loads are redistributed quasi-statically (statically determinate over the three
stations, with the c.m. height as lever arm). Heave and the ship's own accelerations are not modelled.
"""

from __future__ import annotations

import math

from ._jit import jit

MAX_COMPONENTS = 3


@jit
def sinusoid_sum(t, amplitudes, frequencies, phases):
    """Value of sum_k A_k sin(omega_k t + phase_k) (rad for attitude; omega in rad/s)."""
    total = 0.0
    for k in range(amplitudes.shape[0]):
        total += amplitudes[k] * math.sin(frequencies[k] * t + phases[k])
    return total


@jit
def gravity_in_deck_frame(roll, pitch, gravity):
    """Gravity vector in the deck frame, m/s^2, for deck attitude (roll, pitch), rad.

    World = R_y(pitch) R_x(roll) deck, so g_deck = R_x(roll)^T R_y(pitch)^T (0, 0, -g)."""
    sp = math.sin(pitch)
    cp = math.cos(pitch)
    sr = math.sin(roll)
    cr = math.cos(roll)
    # R_y(pitch)^T (0,0,-g) = (g sin(pitch), 0, -g cos(pitch)); then R_x(roll)^T.
    gx = gravity * sp
    gy = -gravity * cp * sr
    gz = -gravity * cp * cr
    return gx, gy, gz
