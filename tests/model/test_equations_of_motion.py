"""Verification of the equations of motion (docs/model.md, "Equations of motion, Eqs (1)-(10)"; paper Eqs
1-10): the plant's q'' and joint reaction against Lagrange's equations of the two planar bodies (sympy,
tests/model/dynamics_reference.py) with the forces the plant reports (probe, tires, drag, the joint's viscous
damping) as loads; and the outputs the plant records are the integrator's right-hand side.
"""

from __future__ import annotations

import numpy as np
import pytest

from heliman_env.model import layout as L
from heliman_env.model.dynamics import derivatives
from tests.model.dynamics_reference import (
    N_RANDOM,
    check_against_lagrangian,
    kinetic_energy,
    make_plant,
    random_reset,
    randomize_geometry,
    refresh,
    sliding_limits,
)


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
