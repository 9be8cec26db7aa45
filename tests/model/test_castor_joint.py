"""The castor joint (docs/model.md, "Castor joint, Eqs (11)-(14)"; paper Eqs 11-15) against the independent
Lagrangian of tests/model/dynamics_reference.py: the Coulomb friction moment consistent with the joint
reaction it produces, the exact lock against a rigid three-DOF Lagrangian, and a joint reaction that does no
work.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliman_env.model import layout as L
from tests.model.dynamics_reference import (
    N_RANDOM,
    check_against_lagrangian,
    external_loads,
    geometry,
    make_plant,
    matrix_b,
    prm_row,
    random_reset,
    randomize_geometry,
    refresh,
    rot,
    sliding_limits,
)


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
