"""Verification of the equations of motion (docs/model.md, "Equations of motion, Eqs (1)-(10)" and
"Castor joint, Eqs (11)-(14)"; paper Eqs 1-15).

Every check compares the plant against something derived here, independently of the model code:
the kinematic and joint-force matrices B and D built from their definitions, a Lagrangian of the two
planar bodies derived with sympy, or an invariant (momentum, energy, dissipation); the probe spring force
(Eq 32) comes from the shared hand calculations of heliman_env/sim/validation/hand.py. Kinetic and potential
energies and momenta are recomputed in this file from q and q' rather than read from the plant.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model import layout as L
from heliman_env.model.dynamics import derivatives
from heliman_env.sim.validation.hand import hand_probe_force

AIRCRAFT = load_aircraft("sh60b")
DECK = load_deck("frigate")


# ------------------------------------------------------------------------------------------------
# Independent kinematics (numpy): deck-frame arms, castor c.m. velocity, energies, momenta
def rot(angle, vx, vy):
    """(vx, vy) rotated by `angle` (arrays broadcast)."""
    c, s = np.cos(angle), np.sin(angle)
    return c * vx - s * vy, s * vx + c * vy


def cross(ax, ay, bx, by):
    return ax * by - ay * bx


def geometry(params):
    """Per-env geometry columns as a dict of arrays."""
    p = np.atleast_2d(params)
    names = ("MASS_H", "INERTIA_H", "MASS_C", "INERTIA_C", "R_BH_X", "R_BH_Y", "R_BC_X", "R_BC_Y",
             "PROBE_X", "PROBE_Y")
    return {n: p[:, getattr(L, "P_" + n)] for n in names}


def castor_state(q, qd, params):
    """Castor c.m. position and velocity in the deck frame, derived from r_C = r_H + R_B/H - R_B/C."""
    g = geometry(params)
    psi, gam = q[:, 2], q[:, 3]
    w = qd[:, 2] + qd[:, 3]
    bhx, bhy = rot(psi, g["R_BH_X"], g["R_BH_Y"])
    bcx, bcy = rot(psi + gam, g["R_BC_X"], g["R_BC_Y"])
    cx = q[:, 0] + bhx - bcx
    cy = q[:, 1] + bhy - bcy
    vcx = qd[:, 0] - qd[:, 2] * bhy + w * bcy
    vcy = qd[:, 1] + qd[:, 2] * bhx - w * bcx
    return cx, cy, vcx, vcy


def kinetic_energy(q, qd, params):
    g = geometry(params)
    _, _, vcx, vcy = castor_state(q, qd, params)
    w = qd[:, 2] + qd[:, 3]
    return 0.5 * (g["MASS_H"] * (qd[:, 0] ** 2 + qd[:, 1] ** 2) + g["INERTIA_H"] * qd[:, 2] ** 2
                  + g["MASS_C"] * (vcx**2 + vcy**2) + g["INERTIA_C"] * w**2)


def momentum(q, qd, params):
    """Linear momentum (x, y) and angular momentum about the deck origin, (N, 3)."""
    g = geometry(params)
    cx, cy, vcx, vcy = castor_state(q, qd, params)
    mh, mc = g["MASS_H"], g["MASS_C"]
    px = mh * qd[:, 0] + mc * vcx
    py = mh * qd[:, 1] + mc * vcy
    lz = (g["INERTIA_H"] * qd[:, 2] + mh * cross(q[:, 0], q[:, 1], qd[:, 0], qd[:, 1])
          + g["INERTIA_C"] * (qd[:, 2] + qd[:, 3]) + mc * cross(cx, cy, vcx, vcy))
    return np.stack([px, py, lz], axis=1)


def probe_spring_energy(plant):
    """Energy of the isotropic bilinear probe spring (Eq 32 integrated), J, from the claw-probe distance."""
    p = plant.params
    psi = plant.q[:, 2]
    rx, ry = rot(psi, p[:, L.P_PROBE_X], p[:, L.P_PROBE_Y])
    dx = plant.claw_position[:, 0] - (plant.q[:, 0] + rx)
    dy = plant.claw_position[:, 1] - (plant.q[:, 1] + ry)
    r = np.hypot(dx, dy)
    ks, c, k = p[:, L.P_PROBE_SOFT_X], p[:, L.P_PROBE_CLEAR_X], p[:, L.P_PROBE_STIFF_X]
    e = r - c
    return np.where(r <= c, 0.5 * ks * r * r, 0.5 * ks * c * c + ks * c * e + 0.5 * k * e * e)


def tire_spring_energy(plant):
    """The tires' storage: 1/2 K_y d^2 of the lateral deflections and 1/2 sigma_0 z^2 of the pre-rolling
    deflections of the rolling resistance (docs/model.md, "Tire")."""
    n = plant.num_tires
    d = plant.state[:, L.Y_TIRE_D : L.Y_TIRE_D + n]
    k = plant.tire_props[:, :n, L.T_STIFFNESS]
    z = plant.state[:, L.Y_TIRE_Z : L.Y_TIRE_Z + n]
    sigma0 = plant.params[:, L.P_TIRE0 + np.arange(n) * L.TIRE_STRIDE + L.TIRE_RR_STIFFNESS]
    return 0.5 * np.sum(k * d * d, axis=1) + 0.5 * np.sum(sigma0 * z * z, axis=1)


def mechanical_energy(plant, tires=False, probe=False):
    e = kinetic_energy(plant.q, plant.qd, plant.params)
    if tires:
        e = e + tire_spring_energy(plant)
    if probe:
        e = e + probe_spring_energy(plant)
    return e


# ------------------------------------------------------------------------------------------------
# B and D from their definitions (Eqs 1-2 and 3-4 of the paper, corrected per docs/model.md)
def matrix_b(psi, gam, rbh_h, rbc_c):
    """6x4 kinematic matrix: body accelerations (x_H, y_H, psi_H, x_C, y_C, theta_C) = B q'' + C."""
    rbh = rot(psi, *rbh_h)
    rbc = rot(psi + gam, *rbc_c)
    b43 = -rbh[1] + rbc[1]
    b44 = rbc[1]
    b53 = rbh[0] - rbc[0]
    b54 = -rbc[0]
    return np.array([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [1.0, 0.0, b43, b44],
        [0.0, 1.0, b53, b54],
        [0.0, 0.0, 1.0, 1.0],
    ])


def matrix_d(psi, gam, rbh_h, rbc_c):
    """6x2 joint-force matrix: the Newton-Euler generalised forces of F_B (+F_B on H at B, -F_B on C at
    B), per unit F_Bx and F_By: forces and moments R x F about each body's c.m."""
    rbh = rot(psi, *rbh_h)
    rbc = rot(psi + gam, *rbc_c)
    return np.array([
        [1.0, 0.0],
        [0.0, 1.0],
        [-rbh[1], rbh[0]],
        [-1.0, 0.0],
        [0.0, -1.0],
        [rbc[1], -rbc[0]],
    ])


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


# ------------------------------------------------------------------------------------------------
# The plant set-up shared by the tests
INTEGRATORS = pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
"""The invariant and dissipation checks below hold for each of the plant's integrators (model/plant.py)."""


def make_plant(n, dt=None, tires=False, drag=False, probe=False, joint_friction=False, integrator="rk4"):
    """n envs, the chosen sub-models on, joint damping off; dt None: the integrator's own step."""
    plant = Plant(AIRCRAFT, DECK, num_envs=n, dt=dt, integrator=integrator)
    plant.set_enabled(tires=tires, drag=drag, probe=probe, joint_friction=joint_friction)
    plant.params[:, L.P_JOINT_DAMPING] = 0.0
    return plant


def randomize_geometry(plant, rng):
    """Random masses, inertias, pivot arms, probe position and tire mounts, per env."""
    n = plant.num_envs
    p = plant.params
    p[:, L.P_MASS_H] = rng.uniform(4e3, 1.2e4, n)
    p[:, L.P_INERTIA_H] = rng.uniform(2e4, 8e4, n)
    p[:, L.P_MASS_C] = rng.uniform(30.0, 300.0, n)
    p[:, L.P_INERTIA_C] = rng.uniform(1.0, 20.0, n)
    p[:, L.P_R_BH_X] = rng.uniform(-4.5, -2.0, n)
    p[:, L.P_R_BH_Y] = rng.uniform(-0.3, 0.3, n)
    p[:, L.P_R_BC_X] = rng.uniform(0.05, 0.6, n)
    p[:, L.P_R_BC_Y] = rng.uniform(-0.1, 0.1, n)
    p[:, L.P_PROBE_X] = rng.uniform(-1.0, 2.0, n)
    p[:, L.P_PROBE_Y] = rng.uniform(-0.5, 0.5, n)
    p[:, L.P_CPX_X] = rng.uniform(-1.0, 1.0, n)
    p[:, L.P_CPX_Y] = rng.uniform(-0.5, 0.5, n)
    p[:, L.P_CPY_X] = rng.uniform(-2.0, 1.0, n)
    p[:, L.P_CPY_Y] = rng.uniform(-0.5, 0.5, n)
    for i in range(plant.num_tires):
        b = L.P_TIRE0 + i * L.TIRE_STRIDE
        p[:, b + L.TIRE_X] += rng.uniform(-0.3, 0.3, n)
        p[:, b + L.TIRE_Y] += rng.uniform(-0.1, 0.1, n)


def random_reset(plant, rng, castor_mode=0, **extra):
    n = plant.num_envs
    kwargs = {
        "x": rng.uniform(-5.0, 5.0, n),
        "y": rng.uniform(-3.0, 3.0, n),
        "heading": rng.uniform(-math.pi, math.pi, n),
        "castor_angle": rng.uniform(-math.pi, math.pi, n),
        "velocity": rng.uniform(-0.5, 0.5, (n, 2)),
        "yaw_rate": rng.uniform(-0.3, 0.3, n),
        "castor_rate": rng.uniform(-2.0, 2.0, n),
        "castor_mode": castor_mode,
    }
    kwargs.update(extra)
    plant.reset(**kwargs)


def refresh(plant):
    """Outputs (q'', forces) at the current state and inputs: a step of zero substeps records them."""
    plant.step(0)


# ------------------------------------------------------------------------------------------------
# Independent Lagrangian of two planar rigid bodies joined at B (sympy)
class Lagrangian:
    """T = 1/2 mH |r_H'|^2 + 1/2 IH q3'^2 + 1/2 mC |r_C'|^2 + 1/2 IC (q3'+q4')^2,
    r_C = r_H + T(q3) R_B/H - T(q3+q4) R_B/C; Lagrange's equations M(q) q'' + h(q, q') = Q."""

    def __init__(self):
        t = sp.Symbol("t")
        fx, fy, fpsi, fgam = (sp.Function(n)(t) for n in ("x", "y", "psi", "gam"))
        mh, ih, mc, ic, bhx, bhy, bcx, bcy = prm = sp.symbols("mh ih mc ic bhx bhy bcx bcy")
        qs = sp.symbols("q0:4")
        qds = sp.symbols("qd0:4")
        qdds = sp.symbols("qdd0:4")
        a, b = sp.symbols("a b")
        g_lock = sp.Symbol("g_lock")

        def r(angle, vx, vy):
            return sp.Matrix([sp.cos(angle) * vx - sp.sin(angle) * vy, sp.sin(angle) * vx + sp.cos(angle) * vy])

        def derive(coords, castor_angle):
            rh = sp.Matrix([fx, fy])
            rc = rh + r(fpsi, bhx, bhy) - r(fpsi + castor_angle, bcx, bcy)
            vh, vc = rh.diff(t), rc.diff(t)
            ke = (mh * vh.dot(vh) + ih * fpsi.diff(t) ** 2 + mc * vc.dot(vc)
                  + ic * (fpsi + castor_angle).diff(t) ** 2) / 2
            n = len(coords)
            eqs = [sp.diff(ke.diff(c.diff(t)), t) - ke.diff(c) for c in coords]
            subs = ([(c.diff(t, 2), qdds[k]) for k, c in enumerate(coords)]
                    + [(c.diff(t), qds[k]) for k, c in enumerate(coords)]
                    + [(c, qs[k]) for k, c in enumerate(coords)])
            eqs = sp.Matrix([e.subs(subs) for e in eqs])
            mass = eqs.jacobian(qdds[:n])
            bias = eqs.subs({v: 0 for v in qdds[:n]})
            # Points fixed in each body: (a, b) in the helicopter frame from H, or in the castor frame from C.
            ph = (rh + r(fpsi, a, b)).subs(subs)
            pc = (rc + r(fpsi + castor_angle, a, b)).subs(subs)
            jh = ph.jacobian(qs[:n])
            jc = pc.jacobian(qs[:n])
            args_q = (qs[:n], prm, g_lock)
            return (sp.lambdify(args_q, mass, "numpy"), sp.lambdify((*args_q, qds[:n]), bias, "numpy"),
                    sp.lambdify((*args_q, a, b), jh, "numpy"), sp.lambdify((*args_q, a, b), jc, "numpy"))

        self._free = derive([fx, fy, fpsi, fgam], fgam)
        self._locked = derive([fx, fy, fpsi], g_lock)

    def _model(self, locked):
        return self._locked if locked else self._free

    def mass(self, q, prm, locked=False, lock_angle=0.0):
        n = 3 if locked else 4
        return np.array(self._model(locked)[0](tuple(q[:n]), tuple(prm), lock_angle), dtype=float)

    def bias(self, q, qd, prm, locked=False, lock_angle=0.0):
        n = 3 if locked else 4
        return np.array(self._model(locked)[1](tuple(q[:n]), tuple(prm), lock_angle, tuple(qd[:n])),
                        dtype=float).ravel()

    def generalised_force(self, q, prm, loads, locked=False, lock_angle=0.0):
        """Q = sum J_i^T F_i for loads (body, a, b, Fx, Fy): body "h" (point (a, b) in the helicopter
        frame from H) or "c" (castor frame from C), force in the deck frame."""
        n = 3 if locked else 4
        model = self._model(locked)
        out = np.zeros(n)
        for body, a, b, fx, fy in loads:
            jac = np.array((model[2] if body == "h" else model[3])(tuple(q[:n]), tuple(prm), lock_angle, a, b),
                           dtype=float)
            out += jac.T @ np.array([fx, fy])
        return out

    def accelerations(self, q, qd, prm, loads, joint_moment=0.0, locked=False, lock_angle=0.0):
        """q'' from M q'' = Q - h; the joint moment M_B (+M_B on H, -M_B on C) gives Q4 = -M_B."""
        rhs = self.generalised_force(q, prm, loads, locked, lock_angle) - self.bias(q, qd, prm, locked, lock_angle)
        if not locked:
            rhs[3] -= joint_moment
        return np.linalg.solve(self.mass(q, prm, locked, lock_angle), rhs)


@pytest.fixture(scope="module")
def lagrangian():
    return Lagrangian()


def prm_row(params):
    g = geometry(params)
    return tuple(float(g[k][0]) for k in ("MASS_H", "INERTIA_H", "MASS_C", "INERTIA_C", "R_BH_X", "R_BH_Y",
                                           "R_BC_X", "R_BC_Y"))


def external_loads(plant, i, tires=False, drag=False):
    """The external forces the plant reports for env i, as (body, a, b, Fx, Fy) deck-frame loads."""
    p = plant.params[i]
    psi, gam = plant.q[i, 2], plant.q[i, 3]
    fp = plant.probe_force[i]
    loads = [("h", p[L.P_PROBE_X], p[L.P_PROBE_Y], fp[0], fp[1])]
    if tires:
        for k in range(plant.num_tires):
            b = L.P_TIRE0 + k * L.TIRE_STRIDE
            on_castor = p[b + L.TIRE_BODY] > 0.5
            heading = psi + gam if on_castor else psi
            fx, fy = rot(heading, plant.tire_longitudinal_force[i, k], plant.tire_lateral_force[i, k])
            loads.append(("c" if on_castor else "h", p[b + L.TIRE_X], p[b + L.TIRE_Y], fx, fy))
    if drag:
        fdx, fdy = plant.drag_force[i]
        loads.append(("h", p[L.P_CPX_X], p[L.P_CPX_Y], *rot(psi, fdx, 0.0)))
        loads.append(("h", p[L.P_CPY_X], p[L.P_CPY_Y], *rot(psi, 0.0, fdy)))
    return loads


def relative_error(a, b):
    """Component-wise |a - b| / |b| (|b| floored at 1e-3 of the largest component)."""
    scale = np.maximum(np.abs(b), 1e-3 * np.abs(b).max())
    return np.max(np.abs(a - b) / scale)


def helicopter_force_sum(loads):
    fx = sum(f[3] for f in loads if f[0] == "h")
    fy = sum(f[4] for f in loads if f[0] == "h")
    return np.array([fx, fy])


# ------------------------------------------------------------------------------------------------
# q'' against the Lagrangian
N_RANDOM = 12


def check_against_lagrangian(plant, lag, tires=False, drag=False, joint_moment=None, locked=False):
    """q'' and F_B of every env against Lagrange's equations with the plant's external forces as loads."""
    worst_qdd = 0.0
    worst_fb = 0.0
    for i in range(plant.num_envs):
        prm = prm_row(plant.params[i])
        loads = external_loads(plant, i, tires=tires, drag=drag)
        q, qd = plant.q[i].copy(), plant.qd[i].copy()
        lock_angle = plant.params[i, L.P_LOCK_0]
        mb = 0.0 if joint_moment is None else joint_moment(plant, i)
        qdd = lag.accelerations(q, qd, prm, loads, joint_moment=mb, locked=locked, lock_angle=lock_angle)
        if locked:
            qdd = np.append(qdd, 0.0)
        worst_qdd = max(worst_qdd, relative_error(plant.qdd[i], qdd))
        # Newton on the helicopter alone gives the joint reaction: mH r_H'' = sum F_H + F_B.
        fb = prm[0] * qdd[:2] - helicopter_force_sum(loads)
        scale = max(np.abs(fb).max(), np.abs(helicopter_force_sum(loads)).max(), 1.0)
        worst_fb = max(worst_fb, np.abs(plant.joint_reaction[i] - fb).max() / scale)
    return worst_qdd, worst_fb


def test_qdd_matches_lagrangian_with_probe_force(lagrangian):
    rng = np.random.default_rng(10)
    plant = make_plant(N_RANDOM)
    randomize_geometry(plant, rng)
    random_reset(plant, rng)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    refresh(plant)
    err_qdd, err_fb = check_against_lagrangian(plant, lagrangian)
    print(f"probe force: q'' rel err {err_qdd:.2e}, F_B rel err {err_fb:.2e}")
    assert err_qdd < 1e-10
    assert err_fb < 1e-10


def sliding_limits(plant):
    n = plant.num_tires
    tp = plant.tire_props[:, :n]
    return plant.params[:, [L.P_MU]] * tp[:, :, L.T_LOAD] / tp[:, :, L.T_STIFFNESS]


@pytest.mark.parametrize("drag", [False, True], ids=["tires", "tires+drag"])
def test_qdd_matches_lagrangian_with_tire_forces(lagrangian, drag):
    """Tires on: the tire forces the plant reports (tire frame, at the tire mounts) as given loads."""
    rng = np.random.default_rng(11 + drag)
    plant = make_plant(N_RANDOM, tires=True, drag=drag)
    randomize_geometry(plant, rng)
    d = rng.uniform(-0.9, 0.9, (N_RANDOM, plant.num_tires)) * sliding_limits(plant)
    random_reset(plant, rng, tire_deflections=d)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    if drag:
        plant.set_wind(rng.uniform(-20, 20, N_RANDOM), rng.uniform(-20, 20, N_RANDOM))
    refresh(plant)
    assert np.all(np.abs(plant.tire_lateral_force) > 1.0)  # the tire forces really enter
    assert np.all(np.abs(plant.tire_longitudinal_force) > 1.0)
    if drag:
        assert np.all(np.abs(plant.drag_force).max(axis=1) > 1.0)
    err_qdd, err_fb = check_against_lagrangian(plant, lagrangian, tires=True, drag=drag)
    print(f"tires (drag {drag}): q'' rel err {err_qdd:.2e}, F_B rel err {err_fb:.2e}")
    assert err_qdd < 1e-10
    assert err_fb < 1e-10


def test_qdd_matches_lagrangian_with_joint_viscous_damping(lagrangian):
    """Eq 13 with the sign convention of docs/model.md: M_B = C_B r_mu^2 q4' (+M_B on H, -M_B on C), so
    Q4 = -M_B."""
    rng = np.random.default_rng(13)
    plant = make_plant(N_RANDOM)
    randomize_geometry(plant, rng)
    plant.params[:, L.P_JOINT_DAMPING] = rng.uniform(1e3, 2e4, N_RANDOM)
    plant.params[:, L.P_KINGPIN_RADIUS] = rng.uniform(0.02, 0.1, N_RANDOM)
    random_reset(plant, rng)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    refresh(plant)

    def moment(plant, i):
        p = plant.params[i]
        return p[L.P_JOINT_DAMPING] * p[L.P_KINGPIN_RADIUS] ** 2 * plant.qd[i, 3]

    expected = np.array([moment(plant, i) for i in range(N_RANDOM)])
    np.testing.assert_allclose(plant.joint_moment, expected, rtol=1e-12)
    assert np.all(plant.joint_moment * plant.qd[:, 3] > 0.0)  # power -M_B q4' < 0
    err_qdd, err_fb = check_against_lagrangian(plant, lagrangian, joint_moment=moment)
    assert err_qdd < 1e-10
    assert err_fb < 1e-10


def test_coulomb_friction_moment_is_consistent_with_the_joint_reaction(lagrangian):
    """Eq 12 corrected, solved exactly: M_B = sgn(q4') mu_B r_mu (1 - exp(-beta |q4'|)) |F_B| + C_B r^2 q4'
    with F_B the reaction the same M_B produces (Newton on H with the Lagrangian q'')."""
    rng = np.random.default_rng(14)
    plant = make_plant(N_RANDOM, joint_friction=True)
    randomize_geometry(plant, rng)
    p = plant.params
    p[:, L.P_JOINT_FRICTION] = rng.uniform(0.05, 0.5, N_RANDOM)
    p[:, L.P_KINGPIN_RADIUS] = rng.uniform(0.02, 0.2, N_RANDOM)
    p[:, L.P_JOINT_SMOOTHING] = rng.uniform(1.0, 10.0, N_RANDOM)
    p[:, L.P_JOINT_DAMPING] = rng.choice([0.0, 5e3], N_RANDOM)
    random_reset(plant, rng)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    refresh(plant)
    mb = plant.joint_moment.copy()
    assert np.all(mb * plant.qd[:, 3] > 0.0)
    err_qdd, err_fb = check_against_lagrangian(plant, lagrangian, joint_moment=lambda pl, i: mb[i])
    assert err_qdd < 1e-10
    assert err_fb < 1e-10
    for i in range(N_RANDOM):
        gd = plant.qd[i, 3]
        r = p[i, L.P_KINGPIN_RADIUS]
        gain = math.copysign(p[i, L.P_JOINT_FRICTION] * r * (1 - math.exp(-p[i, L.P_JOINT_SMOOTHING] * abs(gd))), gd)
        expected = gain * np.hypot(*plant.joint_reaction[i]) + p[i, L.P_JOINT_DAMPING] * r * r * gd
        assert mb[i] == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("tires", [False, True], ids=["probe", "probe+tires"])
def test_locked_castor_matches_rigid_three_dof_lagrangian(lagrangian, tires):
    """castor_mode 1 at its lock angle: the exact lock (q4'' = 0) against a 3-DOF rigid-body Lagrangian;
    the lock moment M_B against the 4-DOF Lagrangian's q4 row (Q4 = -M_B)."""
    rng = np.random.default_rng(15 + tires)
    plant = make_plant(N_RANDOM, tires=tires)
    randomize_geometry(plant, rng)
    lock = rng.uniform(-math.pi, math.pi, N_RANDOM)
    lock[0] = 0.0
    plant.params[:, L.P_LOCK_0] = lock
    d = rng.uniform(-0.9, 0.9, (N_RANDOM, plant.num_tires)) * sliding_limits(plant)
    random_reset(plant, rng, castor_mode=1, castor_angle=lock, castor_rate=0.0, tire_deflections=d)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    refresh(plant)
    assert np.all(plant.castor_locked)
    assert np.all(plant.qdd[:, 3] == 0.0)
    err_qdd, err_fb = check_against_lagrangian(plant, lagrangian, tires=tires, locked=True)
    print(f"locked (tires {tires}): q'' rel err {err_qdd:.2e}, F_B rel err {err_fb:.2e}")
    assert err_qdd < 1e-10
    assert err_fb < 1e-10
    worst = 0.0
    for i in range(N_RANDOM):
        q, qd, qdd = plant.q[i].copy(), plant.qd[i].copy(), plant.qdd[i].copy()
        prm = prm_row(plant.params[i])
        loads = external_loads(plant, i, tires=tires)
        row = lagrangian.mass(q, prm)[3] @ qdd + lagrangian.bias(q, qd, prm)[3]
        q4 = lagrangian.generalised_force(q, prm, loads)[3]
        mb = q4 - row
        scale = max(abs(mb), np.abs(lagrangian.mass(q, prm)[3, 2] * qdd[2]), 1e-6)
        worst = max(worst, abs(plant.joint_moment[i] - mb) / scale)
    assert worst < 1e-9


def test_joint_reaction_does_no_work_in_the_plant(lagrangian):
    """F_B . V_B(from H) - F_B . V_B(from C) = 0, with the castor velocity taken from the plant's momentum;
    and d(KE)/dt from the plant's q'' (Newton-Euler form with B and C of this file) equals the power of the
    external forces alone, -M_B q4' included."""
    rng = np.random.default_rng(20)
    plant = make_plant(N_RANDOM, tires=True)
    randomize_geometry(plant, rng)
    plant.params[:, L.P_JOINT_DAMPING] = 5e3
    d = rng.uniform(-0.9, 0.9, (N_RANDOM, plant.num_tires)) * sliding_limits(plant)
    random_reset(plant, rng, tire_deflections=d)
    plant.set_probe_force(rng.uniform(-2e4, 2e4, N_RANDOM), rng.uniform(-2e4, 2e4, N_RANDOM))
    refresh(plant)
    g = geometry(plant.params)
    q, qd, qdd = plant.q, plant.qd, plant.qdd
    psi, gam = q[:, 2], q[:, 3]
    w = qd[:, 2] + qd[:, 3]
    bhx, bhy = rot(psi, g["R_BH_X"], g["R_BH_Y"])
    bcx, bcy = rot(psi + gam, g["R_BC_X"], g["R_BC_Y"])
    mom = plant.momentum()
    vcx = (mom[:, 0] - g["MASS_H"] * qd[:, 0]) / g["MASS_C"]
    vcy = (mom[:, 1] - g["MASS_H"] * qd[:, 1]) / g["MASS_C"]
    vbh = np.stack([qd[:, 0] - qd[:, 2] * bhy, qd[:, 1] + qd[:, 2] * bhx], axis=1)
    vbc = np.stack([vcx - w * bcy, vcy + w * bcx], axis=1)
    fb = plant.joint_reaction
    power = np.sum(fb * vbh, axis=1) - np.sum(fb * vbc, axis=1)
    scale = np.hypot(*fb.T) * np.hypot(*vbh.T)
    assert np.all(scale > 0.0)
    assert np.all(np.abs(power) <= 1e-9 * scale)

    for i in range(N_RANDOM):
        b = matrix_b(psi[i], gam[i], (g["R_BH_X"][i], g["R_BH_Y"][i]), (g["R_BC_X"][i], g["R_BC_Y"][i]))
        c = np.array([0.0, 0.0, 0.0,
                      -bhx[i] * qd[i, 2] ** 2 + bcx[i] * w[i] ** 2, -bhy[i] * qd[i, 2] ** 2 + bcy[i] * w[i] ** 2, 0.0])
        acc = b @ qdd[i] + c
        vel = b @ qd[i]
        m6 = np.array([g["MASS_H"][i], g["MASS_H"][i], g["INERTIA_H"][i], g["MASS_C"][i], g["MASS_C"][i],
                       g["INERTIA_C"][i]])
        ke_rate = np.sum(m6 * vel * acc)
        loads = external_loads(plant, i, tires=True)
        external = lagrangian.generalised_force(q[i], prm_row(plant.params[i]), loads) @ qd[i]
        external -= plant.joint_moment[i] * qd[i, 3]
        size = np.sum(np.abs(m6 * vel * acc))
        assert ke_rate == pytest.approx(external, abs=1e-10 * size)


# ------------------------------------------------------------------------------------------------
# Invariants
def free_plant(n, rng, dt=None, integrator="rk4"):
    """Tires, drag and probe off, joint friction and damping off, castor free, all rates nonzero."""
    plant = make_plant(n, dt=dt, integrator=integrator)
    randomize_geometry(plant, rng)
    random_reset(plant, rng)
    return plant


@INTEGRATORS
def test_momentum_and_energy_conserved_without_external_forces(integrator):
    """Both integrators at a 0.01 s step (the adaptive one then takes internal steps of at most 0.01 s), where
    RK4's own error is far below the bounds: any drift beyond them would be a force the model does not have."""
    rng = np.random.default_rng(30)
    plant = free_plant(4, rng, dt=0.01, integrator=integrator)
    p0 = momentum(plant.q, plant.qd, plant.params)
    e0 = kinetic_energy(plant.q, plant.qd, plant.params)
    worst_p = worst_l = worst_e = 0.0
    for _ in range(20):
        plant.step(round(1.0 / plant.dt))
        p = momentum(plant.q, plant.qd, plant.params)
        worst_p = max(worst_p, np.max(np.hypot(*(p - p0)[:, :2].T) / np.hypot(*p0[:, :2].T)))
        worst_l = max(worst_l, np.max(np.abs(p - p0)[:, 2] / np.abs(p0[:, 2])))
        worst_e = max(worst_e, np.max(np.abs(kinetic_energy(plant.q, plant.qd, plant.params) - e0) / e0))
    np.testing.assert_allclose(plant.time, 20.0)
    print(f"free motion 20 s: linear {worst_p:.2e}, angular {worst_l:.2e}, energy {worst_e:.2e}")
    np.testing.assert_allclose(plant.momentum(), momentum(plant.q, plant.qd, plant.params), rtol=1e-12)
    assert worst_p < 1e-9
    assert worst_l < 1e-9
    assert worst_e < 1e-9


# ------------------------------------------------------------------------------------------------
# Probe spring only: energy conserved to integrator accuracy
def probe_only_plant(dt, claw_offsets, velocities):
    """Probe on (isotropic default spring, damping 1e-12), tires and drag off, joint friction and damping
    off, castor free, claw held still, RSD force limit out of the way."""
    n = len(claw_offsets)
    plant = make_plant(n, dt=dt, probe=True)
    p = plant.params
    p[:, L.P_PROBE_DAMP_X] = 1e-12
    p[:, L.P_PROBE_DAMP_Y] = 1e-12
    p[:, L.P_RSD_FORCE_MAX] = 1e9
    assert np.all(p[:, L.P_PROBE_SOFT_X] == p[:, L.P_PROBE_SOFT_Y])  # isotropic: a potential exists
    assert np.all(p[:, L.P_PROBE_STIFF_X] == p[:, L.P_PROBE_STIFF_Y])
    assert np.all(p[:, L.P_PROBE_CLEAR_X] == p[:, L.P_PROBE_CLEAR_Y])
    heading = np.linspace(-1.0, 1.0, n)
    px = p[:, L.P_PROBE_X] * np.cos(heading)
    py = p[:, L.P_PROBE_X] * np.sin(heading)
    plant.reset(heading=heading, claw=np.stack([px, py], axis=1) + np.asarray(claw_offsets),
                velocity=np.asarray(velocities), yaw_rate=0.01, castor_rate=0.3)
    return plant


def energy_drift(plant, duration, chunk_s=0.5, probe=True, tires=False):
    e0 = mechanical_energy(plant, tires=tires, probe=probe)
    chunk = round(chunk_s / plant.dt)
    worst = np.zeros(plant.num_envs)
    rmin = np.inf
    for _ in range(round(duration / chunk_s)):
        plant.step(chunk)
        worst = np.maximum(worst, np.abs(mechanical_energy(plant, tires=tires, probe=probe) - e0) / e0)
        rmin = min(rmin, np.hypot(*(plant.claw_position - plant.probe_position).T).min())
    return worst, rmin


def orbiting_probe(dt):
    """The probe orbits the claw 15 mm out, inside the large-stiffness branch (past the 10 mm clearance)
    all the time, so the force is smooth and RK4 keeps its order."""
    p = AIRCRAFT
    r = 0.015
    force = hand_probe_force(r, p.probe_soft_stiffness[0], p.probe_clearance[0], p.probe_stiffness[0])
    v = math.sqrt(force * r / p.total_mass)
    offsets = [(r, 0.0), (0.0, r), (-r * 0.6, r * 0.8)]
    velocities = [(0.0, v), (-v, 0.0), (-0.8 * v, -0.6 * v)]
    return probe_only_plant(dt, offsets, velocities)


def test_probe_spring_conserves_energy_to_rk4_accuracy():
    err1, rmin = energy_drift(orbiting_probe(0.01), 60.0)
    assert rmin > AIRCRAFT.probe_clearance[0]  # loaded past the clearance throughout
    err2, _ = energy_drift(orbiting_probe(0.005), 60.0)
    ratio = err1.max() / err2.max()
    print(f"probe spring 60 s: rel energy error {err1.max():.2e} (dt 0.01), {err2.max():.2e} (dt 0.005), "
          f"ratio {ratio:.1f}")
    assert err1.max() < 2e-4
    assert ratio > 12.0  # at least fourth order (measured about 32: fifth order in energy)


def test_probe_spring_energy_through_the_clearance_knee():
    """Radial oscillation through the soft branch and the knee at the clearance: the force is only C0
    there, RK4 drops to low order, but the energy still holds to 1e-2 over 60 s at the default step."""
    offsets = [(0.015, 0.0), (0.0, -0.02)]
    velocities = [(0.0, 0.0), (0.0, 0.0)]
    err1, rmin = energy_drift(probe_only_plant(0.01, offsets, velocities), 60.0)
    err4, _ = energy_drift(probe_only_plant(0.0025, offsets, velocities), 60.0)
    print(f"probe knee 60 s: rel energy error {err1.max():.2e} (dt 0.01), {err4.max():.2e} (dt 0.0025)")
    assert rmin < AIRCRAFT.probe_clearance[0]
    assert err1.max() < 1e-2
    assert err4.max() < err1.max() / 4.0


# ------------------------------------------------------------------------------------------------
# Dissipation: each dissipative element alone never adds energy
def energy_history(plant, duration, tires=False, probe=False, each_step=None):
    e = [mechanical_energy(plant, tires=tires, probe=probe)]
    for _ in range(round(duration / plant.dt)):
        plant.step(1)
        e.append(mechanical_energy(plant, tires=tires, probe=probe))
        if each_step is not None:
            each_step(plant)
    return np.array(e)


def assert_dissipative(e, min_loss):
    """Non-increasing step to step (1e-9 of the initial energy for round-off), and a real overall loss."""
    rise = np.diff(e, axis=0) / e[0]
    assert rise.max() <= 1e-9, f"energy rose by {rise.max():.2e} of E0 in one step"
    assert np.all(e[-1] < (1.0 - min_loss) * e[0]), f"overall loss only {1 - (e[-1] / e[0]).max():.2e}"


def moving_free_plant(n, integrator="rk4", **enabled):
    """Tires, drag and probe off (unless enabled), joint friction and damping off, everything moving."""
    plant = make_plant(n, integrator=integrator, **enabled)
    plant.reset(velocity=np.array([[0.3, 0.0], [0.0, 0.2], [0.1, -0.1]])[:n], yaw_rate=0.05,
                castor_rate=np.array([2.0, -3.0, 1.0])[:n], castor_angle=np.array([0.0, 1.0, 2.0])[:n])
    return plant


@INTEGRATORS
def test_castor_coulomb_friction_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator, joint_friction=True)
    plant.params[:, L.P_JOINT_FRICTION] = 0.5
    plant.params[:, L.P_KINGPIN_RADIUS] = 0.1
    powers = []
    e = energy_history(plant, 20.0, each_step=lambda pl: powers.append(-pl.joint_moment * pl.qd[:, 3]))
    assert np.max(powers) <= 0.0
    assert_dissipative(e, min_loss=0.01)


@INTEGRATORS
def test_castor_viscous_damping_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator)
    plant.params[:, L.P_JOINT_DAMPING] = 8000.0
    e = energy_history(plant, 20.0)
    assert_dissipative(e, min_loss=0.01)
    assert np.all(np.abs(plant.qd[:, 3]) < 0.01)  # the relative rotation is damped out


@INTEGRATORS
def test_probe_damping_alone_dissipates(integrator):
    plant = moving_free_plant(3, integrator, probe=True)
    plant.params[:, L.P_RSD_FORCE_MAX] = 1e9  # no claw yield: the damper is the only loss
    plant.reset(velocity=np.array([[0.05, 0.0], [0.0, 0.02], [0.01, -0.01]]), yaw_rate=0.01, castor_rate=0.5)
    e = energy_history(plant, 10.0, probe=True)
    assert_dissipative(e, min_loss=0.1)


@INTEGRATORS
def test_rolling_resistance_alone_dissipates(integrator):
    """Rolling straight (no slip, so no lateral tire force): Eq 16 alone slows the aircraft."""
    plant = make_plant(3, tires=True, integrator=integrator)
    heading = np.array([0.0, math.pi, 1.0])
    speed = np.array([0.3, -0.2, 0.1])
    plant.reset(heading=heading, velocity=np.stack([speed * np.cos(heading), speed * np.sin(heading)], axis=1))
    lateral = []
    e = energy_history(plant, 10.0, tires=True,
                       each_step=lambda pl: lateral.append(np.abs(pl.tire_lateral_force).max()))
    assert max(lateral) < 1e-6
    assert_dissipative(e, min_loss=0.5)


def pushed_sideways(damping, integrator="rk4"):
    """Tires on, mu_rr = 0, the aircraft at rest pushed sideways along its own y axis. Yaw is frozen
    (huge I_H) and the castor locked trailing, so no tire rolls: each hub moves only laterally, d' = -v,
    and the lateral damping C_y is the one loss (or none with damping=False)."""
    plant = make_plant(3, tires=True, integrator=integrator)
    p = plant.params
    p[:, L.P_MU_RR] = 0.0
    p[:, L.P_INERTIA_H] = 1e12
    if not damping:
        for i in range(plant.num_tires):
            p[:, L.P_TIRE0 + i * L.TIRE_STRIDE + L.TIRE_DAMPING] = 0.0
    heading = np.array([0.0, 0.7, -2.0])
    speed = np.array([0.2, -0.1, 0.15])
    plant.reset(heading=heading, castor_mode=1, castor_angle=0.0,
                velocity=np.stack([-speed * np.sin(heading), speed * np.cos(heading)], axis=1))
    assert np.all(plant.castor_locked)
    return plant


@INTEGRATORS
def test_tire_lateral_damping_alone_dissipates(integrator):
    sliding = []
    e = energy_history(pushed_sideways(True, integrator), 5.0, tires=True,
                       each_step=lambda pl: sliding.append(pl.tire_sliding.any()))
    assert not any(sliding)
    assert_dissipative(e, min_loss=0.5)
    # The same motion without C_y keeps its energy (to RK4 accuracy): the loss above is the damping's.
    e0 = energy_history(pushed_sideways(False, integrator), 5.0, tires=True)
    assert np.max(np.abs(e0[-1] / e0[0] - 1.0)) < 1e-3


@INTEGRATORS
def test_tires_pushed_sideways_do_not_add_energy_default_aircraft(integrator):
    """The default aircraft at rest pushed sideways, tires on, mu_rr = 0, castor free, yaw free. The tire
    forces yaw it, so the main tires roll slowly at small slip while their force builds: KE + sum 1/2 K d^2
    must still never rise. (With Eq 28's build-up length L_y it rose by about 2.6e-4 of E0 in one step: the
    tire charged K d faster than the hub travelled, by 1 + L_h/L_y; the secant build-up length fixes it,
    see test_rolling_tire_transient_returns_no_net_work_over_a_cycle.)"""
    plant = make_plant(3, tires=True, integrator=integrator)
    plant.params[:, L.P_MU_RR] = 0.0
    plant.reset(heading=np.array([0.0, 0.5, 1.0]), velocity=np.array([[0.0, 0.2], [0.0, -0.1], [0.0, 0.3]]))
    e = energy_history(plant, 5.0, tires=True)
    assert_dissipative(e, min_loss=0.1)


def test_rolling_tire_transient_returns_no_net_work_over_a_cycle():
    """A passive tire cannot return more work to its hub than it received over a cycle that brings its
    state back (d = 0 at both ends). Cycle on the default main tire: roll at u = 0.2 m/s while the hub
    moves sideways at v = 0.01 m/s (slip 0.05 rad, below saturation) for 0.5 s, stop rolling, then let the
    deflection spring back to zero at rest (d' = -v, property (b)). Hub power F_y v integrated (midpoint)."""
    from heliman_env.model.tire import lateral_deflection_rate, lateral_force

    plant = make_plant(1, tires=True)
    load, _, k, lu, _ly, corner = plant.tire_props[0, 0]
    mu = plant.params[0, L.P_MU]

    def run(u, v, duration, d, dt=1e-4):
        work = 0.0
        for _ in range(round(duration / dt)):
            r1 = lateral_deflection_rate(d, u, v, k, lu, corner, load, mu)
            mid = d + 0.5 * dt * r1
            r2 = lateral_deflection_rate(mid, u, v, k, lu, corner, load, mu)
            work += lateral_force(k, mid, 0.0, r2, load, mu) * v * dt
            d += dt * r2
        return d, work

    d1, w_in = run(0.2, 0.01, 0.5, 0.0)
    assert d1 < 0.0 and abs(k * d1) < 0.5 * mu * load  # built up, far from sliding
    d2, w_out = run(0.0, d1 / 0.1, 0.1, d1)
    assert abs(d2) < 1e-9
    net = w_in + w_out
    print(f"tire cycle: work to hub while rolling {w_in:+.3f} J, at rest {w_out:+.3f} J, net {net:+.3f} J")
    assert net <= 1e-6 * abs(w_in)


def test_recorded_outputs_are_the_derivatives_at_the_current_state():
    """refresh() (a step of zero substeps) reports exactly what dynamics.derivatives gives on the state row,
    so the q'' compared with the Lagrangian above are the integrator's right-hand side."""
    rng = np.random.default_rng(40)
    plant = make_plant(4, tires=True, drag=True)
    randomize_geometry(plant, rng)
    random_reset(plant, rng, tire_deflections=rng.uniform(-1e-3, 1e-3, (4, plant.num_tires)))
    plant.set_probe_force(rng.uniform(-2e4, 2e4, 4), rng.uniform(-2e4, 2e4, 4))
    plant.set_wind(5.0, -3.0)
    refresh(plant)
    np.testing.assert_allclose(plant.kinetic_energy(), kinetic_energy(plant.q, plant.qd, plant.params), rtol=1e-12)
    for i in range(4):
        row = plant.state[i].copy()
        dy = np.zeros(L.NY)
        out = np.zeros(L.NO)
        derivatives(row[: L.NY], 0.0, 0.0, 0.0, plant.params[i], plant.tire_props[i], plant.inputs[i], row,
                    np.zeros((6, 8)), dy, out, True)
        np.testing.assert_array_equal(dy[L.Y_XD : L.Y_GAMMAD + 1], plant.qdd[i])
        np.testing.assert_array_equal(out[L.O_JOINT_FX : L.O_JOINT_FY + 1], plant.joint_reaction[i])
        np.testing.assert_array_equal(dy[L.Y_X : L.Y_GAMMA + 1], plant.qd[i])
