"""Consistency of the batched HeliMan plant (docs/model.md): an env of a batch equals a single env bit for bit
(serial and parallel), a snapshot restored reproduces the continuation (into another env too), fresh plants
are deterministic, and the peak probe force is the largest over the physics steps.

Every expected value is either worked out by hand from the documented parameters (the values of
heliman_env/data/*.toml, checked in test_statics.py; tests/model/plant_reference.py), in the test or with the
shared hand calculations of heliman_env/sim/validation/hand.py, or is an invariant (symmetry, bit-for-bit
reproducibility). No expected number is taken from a run of the code under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from heliman_env.model import Plant
from heliman_env.model import layout as L

# ======================================================================================= 8-9. batches
N_BATCH = 5
BATCH_INITIAL = {
    "x": np.array([0.0, 1.0, 2.0, -1.0, 5.0]),
    "y": np.array([0.0, 0.2, -0.3, 0.1, 0.0]),
    "heading": np.radians([0.0, 5.0, -10.0, 20.0, 3.0]),
    "castor_angle": np.radians([0.0, 90.0, -45.0, 170.0, 10.0]),
    "castor_mode": np.array([0, 0, 1, 0, 0]),
}


def batch_inputs(k: int):
    """Different, time-varying inputs per env at outer step k."""
    i = np.arange(N_BATCH)
    vx = 0.25 * np.sin(0.01 * k + i)
    vy = 0.10 * np.cos(0.013 * k + 2.0 * i)
    float_on = (k // 100 + i) % 3 == 0
    wind_x = np.array([-10.0, 0.0, 5.0, -3.0, 8.0]) * (k > 200)
    wind_y = np.array([0.0, 3.0, -2.0, 1.0, 0.0])
    mode = np.where((k > 300) & (i == 1), 1, BATCH_INITIAL["castor_mode"])
    return vx, vy, float_on, wind_x, wind_y, mode


def apply_inputs(plant: Plant, k: int, env: int | None = None) -> None:
    vx, vy, float_on, wind_x, wind_y, mode = batch_inputs(k)
    sel = slice(None) if env is None else env
    plant.set_rsd_velocity(vx[sel], vy[sel])
    plant.set_float(float_on[sel])
    plant.set_wind(wind_x[sel], wind_y[sel])
    plant.set_castor_mode(mode[sel])


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_env_equals_a_single_env_bit_for_bit(aircraft, deck, parallel):
    batch = Plant(aircraft, deck, num_envs=N_BATCH, parallel=parallel)
    batch.reset(**BATCH_INITIAL)
    singles = [Plant(aircraft, deck, num_envs=1) for _ in range(N_BATCH)]
    for i, single in enumerate(singles):
        single.reset(**{key: value[i] for key, value in BATCH_INITIAL.items()})
    for k in range(500):  # 500 x 2 steps of 0.01 s
        apply_inputs(batch, k)
        batch.step(2)
        for i, single in enumerate(singles):
            apply_inputs(single, k, env=i)
            single.step(2)
    assert len({tuple(np.round(batch.q[i], 6)) for i in range(N_BATCH)}) == N_BATCH  # envs really differ
    for i, single in enumerate(singles):
        assert np.array_equal(batch.state[i], single.state[0]), f"env {i} state"
        assert np.array_equal(batch.outputs[i], single.outputs[0]), f"env {i} outputs"
        assert np.array_equal(batch.tire_props[i], single.tire_props[0]), f"env {i} tire properties"


def run_recorded(plant: Plant, k0: int, n: int) -> np.ndarray:
    rows = []
    for k in range(k0, k0 + n):
        apply_inputs(plant, k)
        plant.step(3)
        rows.append(np.concatenate([plant.state.ravel(), plant.outputs.ravel()]))
    return np.array(rows)


def test_snapshot_restore_reproduces_the_continuation_bit_for_bit(aircraft, deck):
    plant = Plant(aircraft, deck, num_envs=N_BATCH)
    plant.reset(**BATCH_INITIAL)
    run_recorded(plant, 0, 150)
    snap = plant.snapshot()
    first = run_recorded(plant, 150, 200)
    plant.restore(snap)
    second = run_recorded(plant, 150, 200)
    assert np.array_equal(first, second)
    # restoring into a fresh plant continues the same way
    other = Plant(aircraft, deck, num_envs=N_BATCH)
    other.restore(snap)
    assert np.array_equal(run_recorded(other, 150, 200), first)


def test_snapshot_of_one_env_restored_into_another(aircraft, deck):
    plant = Plant(aircraft, deck, num_envs=N_BATCH)
    plant.reset(**BATCH_INITIAL)
    run_recorded(plant, 0, 100)
    snap = plant.snapshot(env_ids=1)
    plant.restore(snap, env_ids=3)
    assert np.array_equal(plant.state[3], plant.state[1])
    plant.step(200)  # the same inputs now held in both (restore copies the inputs too)
    assert np.array_equal(plant.state[3], plant.state[1])
    assert np.array_equal(plant.outputs[3], plant.outputs[1])


def test_fresh_plants_are_deterministic(aircraft, deck):
    runs = []
    for _ in range(2):
        plant = Plant(aircraft, deck, num_envs=N_BATCH)
        plant.reset(**BATCH_INITIAL)
        runs.append(run_recorded(plant, 0, 300))
    assert np.all(np.isfinite(runs[0]))
    assert np.array_equal(runs[0], runs[1])


def test_peak_probe_force_is_the_largest_over_the_physics_steps(aircraft, deck):
    """A step of n physics steps reports as `peak_probe_force` the largest probe force of its n + 1 states:
    the same motion taken one physics step per call gives that force series directly. A side wind applied
    to the aircraft at rest loads the probe in a transient that overshoots within the first second, so the
    peak of a 1 s step lies inside it, above the force it ends with (the end value alone would miss it)."""
    n = 100  # 1 s of physics steps
    plants = [Plant(aircraft, deck, num_envs=1) for _ in range(2)]
    for p in plants:
        p.reset()
        p.set_wind(0.0, 16.0)  # m/s, across the deck
        p.update_outputs()
    whole, single = plants
    assert whole.readout[0, L.R_PEAK_PROBE_FORCE] == whole.readout[0, L.R_PROBE_FORCE]  # no step yet
    whole.step(n)
    series = []
    for _ in range(n):
        single.step(1)
        series.append(single.readout[0, L.R_PROBE_FORCE])
    assert np.array_equal(whole.state, single.state)  # the same motion, bit for bit
    peak = whole.readout[0, L.R_PEAK_PROBE_FORCE]
    assert peak == max(series)
    assert peak > 1.2 * whole.readout[0, L.R_PROBE_FORCE]  # the transient peaked inside the step
    single.step(1)  # a step starts its peak afresh (not the running maximum of earlier steps)
    assert single.readout[0, L.R_PEAK_PROBE_FORCE] == max(series[-1], single.readout[0, L.R_PROBE_FORCE])
