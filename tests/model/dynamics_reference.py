"""The independent reference of the equations-of-motion tests (test_kinematics, test_equations_of_motion,
test_castor_joint, test_energy; docs/model.md, "Equations of motion, Eqs (1)-(10)" and "Castor joint, Eqs
(11)-(14)"; paper Eqs 1-15), derived here independently of the model code: the kinematic and joint-force
matrices B and D built from their definitions, a Lagrangian of the two planar bodies derived with sympy, and
the kinetic and potential energies and momenta recomputed from q and q' rather than read from the plant;
and the plant set-up the tests share.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.model import layout as L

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


# ------------------------------------------------------------------------------------------------
# The plant set-up shared by the tests
INTEGRATORS = ("rk4", "adaptive")
"""The plant's integrators (model/plant.py): the invariant and dissipation checks hold for each."""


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


def sliding_limits(plant):
    n = plant.num_tires
    tp = plant.tire_props[:, :n]
    return plant.params[:, [L.P_MU]] * tp[:, :, L.T_LOAD] / tp[:, :, L.T_STIFFNESS]
