"""The kinematic and joint-force matrices B and D (docs/model.md, "Equations of motion, Eqs (1)-(10)"; paper
Eqs 1-4) against their definitions (tests/model/dynamics_reference.py): B^T D = 0, B's castor rows the
Jacobian of the castor position, and B^T M B the mass matrix of the sympy Lagrangian.
"""

from __future__ import annotations

import math

import numpy as np

from tests.model.dynamics_reference import (
    matrix_b,
    matrix_d,
    rot,
)


def test_b_transpose_d_is_zero_for_random_geometry():
    """B^T D = 0: the joint reaction does no work on the generalised coordinates (virtual power)."""
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(200):
        psi, gam = rng.uniform(-math.pi, math.pi, 2)
        rbh = rng.uniform(-5.0, 5.0, 2)
        rbc = rng.uniform(-1.0, 1.0, 2)
        b = matrix_b(psi, gam, rbh, rbc)
        d = matrix_d(psi, gam, rbh, rbc)
        worst = max(worst, np.abs(b.T @ d).max())
    assert worst < 1e-14


def test_b_matches_numerical_differentiation_of_the_castor_position():
    """B's castor rows are the Jacobian of r_C = r_H + T(q3) R_B/H - T(q3+q4) R_B/C (finite differences)."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, 4)
        rbh = rng.uniform(-5.0, 5.0, 2)
        rbc = rng.uniform(-1.0, 1.0, 2)

        def pos(qq, rbh=rbh, rbc=rbc):
            b = rot(qq[2], *rbh)
            c = rot(qq[2] + qq[3], *rbc)
            return np.array([qq[0] + b[0] - c[0], qq[1] + b[1] - c[1]])

        jac = np.zeros((2, 4))
        h = 1e-6
        for j in range(4):
            e = np.zeros(4)
            e[j] = h
            jac[:, j] = (pos(q + e) - pos(q - e)) / (2 * h)
        b = matrix_b(q[2], q[3], rbh, rbc)
        np.testing.assert_allclose(b[3:5], jac, atol=1e-8)


def test_lagrangian_mass_matrix_is_b_transpose_m_b(lagrangian):
    """Projecting the Newton-Euler system with B^T gives the Lagrangian mass matrix (sympy)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, 4)
        mh, ih, mc, ic = rng.uniform(1e3, 1e4), rng.uniform(1e4, 1e5), rng.uniform(10, 300), rng.uniform(1, 20)
        rbh = rng.uniform(-5.0, 5.0, 2)
        rbc = rng.uniform(-1.0, 1.0, 2)
        b = matrix_b(q[2], q[3], rbh, rbc)
        m6 = np.diag([mh, mh, ih, mc, mc, ic])
        prm = (mh, ih, mc, ic, *rbh, *rbc)
        np.testing.assert_allclose(b.T @ m6 @ b, lagrangian.mass(q, prm), rtol=1e-13, atol=1e-9)
