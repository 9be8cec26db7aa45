"""LQR design from `heliman_env.linearize`: linearise the plant about a 0.2 m/s forward tow (castor free),
reduce it to its slow modes, design a continuous LQR on the reduced model with python-control, check the
closed loop, and fly it on the batched plant from a 2 deg heading error (state feedback every 0.1 s).

    python examples/lqr_design.py
"""

from __future__ import annotations

import numpy as np

import heliman_env
from heliman_env.model import Plant, load_aircraft, load_deck

SPEED = 0.2  # m/s, forward: directionally unstable with the castor free


def design():
    import control

    point = heliman_env.steady_tow(SPEED)
    full = heliman_env.linearize(point)  # 14 named states, inputs claw_vx, claw_vy
    red = heliman_env.reduce_model(full)  # states x, y, psi, gamma, gamma_dot, claw_y
    sys = red.system
    names = list(sys.state_labels)
    Q = np.diag([{"x": 1.0, "y": 100.0, "psi": 300.0, "claw_y": 10.0}.get(n, 1e-3) for n in names])
    R = np.diag([1e3, 1e3])  # on the claw velocity deviations, 1/(m/s)^2
    K, _S, poles = control.lqr(sys, Q, R)
    return point, full, red, np.asarray(K), poles


def fly(point, full, red, K, seconds: float = 30.0) -> list[float]:
    """Headings (deg) every second of the plant under u = -K z, z the reduced state of the measured
    deviation from the steady tow."""
    plant = Plant(load_aircraft(), load_deck(), num_envs=1)
    trim = point.operating_point
    plant.state[0] = trim._s
    plant.state[0, 2] = np.radians(2.0)  # heading error
    plant.update_outputs()
    names = list(full.state_labels)
    x0 = np.array([point.states[n] for n in names])  # the linear model's states (no pre-rolling z_<tire>)
    headings = []
    for k in range(round(seconds / 0.1)):
        q, qd = plant.q[0], plant.qd[0]
        x = np.r_[q, qd, plant.claw_position[0], plant.tire_lateral_deflection[0]]
        dev = x - x0
        dev[names.index("claw_x")] -= dev[names.index("x")]  # the tow moves: only claw_x - x matters
        dev[names.index("x")] = 0.0
        u = -K @ (red.to_reduced @ dev)
        plant.set_rsd_velocity(SPEED + u[0], u[1])
        plant.step(10)
        if k % 10 == 9:
            headings.append(float(np.degrees(plant.q[0, 2])))
    return headings


def main(argv: list[str] | None = None) -> int:
    point, full, red, K, poles = design()
    open_loop = np.linalg.eigvals(np.asarray(red.system.A))
    print(f"reduced model: states {red.coordinates}; open-loop eigenvalues {np.round(open_loop, 3)}")
    print(f"LQR closed-loop eigenvalues {np.round(poles, 3)} (all stable: {bool(np.all(poles.real < 0))})")
    headings = fly(point, full, red, K)
    print("heading every 5 s (deg):", " ".join(f"{h:+.2f}" for h in headings[4::5]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
