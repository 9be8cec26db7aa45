"""The public linear models against the nonlinear plant: the figures of docs/control.md.

    python benchmarks/linear_agreement.py

1. Agreement: from a steady tow, a smooth 2 s pulse (raised cosine, peak 2 mm/s) of one claw velocity; the
   nonlinear plant (`heliman_env.model.systems.PlantRows`, RK45 at rtol 1e-9) against the full linear model
   and its reduction (`linearize(rsd="acceleration")`, `reduce_model`, python-control forced_response), over
   10 s: the largest error of each output as a percentage of that output's peak response (forces: of the
   larger force component's peak).
2. The tow eigenvalue against the kinematic V / l (l: main axle ahead of the probe, from the aircraft file).
3. The reduced models: kept, residualised and left-out (uncontrollable) eigenvalues, the coordinates, and
   the controllability (PBH rank at every eigenvalue; the numerical rank of the controllability matrix of
   the full model and of the reduced one).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import heliman_env  # noqa: E402
from heliman_env.model import Plant, load_aircraft, load_deck  # noqa: E402
from heliman_env.model.systems import PlantRows  # noqa: E402

OUTPUTS = ("y", "psi", "gamma", "claw_y", "x", "probe_fx", "probe_fy", "fy_main_left")


def pulse_errors(speed: float, castor: str, axis: int, amp: float = 0.002, horizon: float = 10.0) -> dict:
    import control
    from scipy.integrate import solve_ivp

    point = heliman_env.steady_tow(speed, castor)
    rows = PlantRows(load_aircraft(), load_deck(), castor)
    x0, u0 = point.state_vector(), point.input_vector()
    t = np.linspace(0.0, horizon, 1001)

    def inputs(s: float) -> np.ndarray:
        u = u0.copy()
        u[axis] += amp * (np.sin(np.pi * s / 2.0) ** 2 if s < 2.0 else 0.0)
        return u

    sol = solve_ivp(lambda s, x: rows.derivative(x, inputs(s)), (0.0, horizon), x0, t_eval=t, rtol=1e-9,
                    atol=1e-12, max_step=0.004)
    nl = np.array([rows.outputs(sol.y[:, k], inputs(t[k])) for k in range(len(t))]) - rows.outputs(x0, u0)
    for name in ("x", "claw_x", "probe_x"):
        nl[:, rows.outputs_names.index(name)] -= speed * t
    lin = heliman_env.linearize(point, castor, rsd="acceleration")
    red = heliman_env.reduce_model(lin)
    a = np.zeros((2, len(t)))
    a[axis] = [amp * (np.pi / 2 * np.sin(np.pi * s) if s < 2.0 else 0.0) for s in t]
    _, y_lin = control.forced_response(lin, t, a)
    _, y_red = control.forced_response(red.system, t, a)
    names = list(lin.output_labels)
    fx, fy = (np.abs(nl[:, rows.outputs_names.index(n)]).max() for n in ("probe_fx", "probe_fy"))
    out = {}
    for name in OUTPUTS:
        if name not in names:
            continue
        ref = nl[:, rows.outputs_names.index(name)]
        peak = max(fx, fy) if name.startswith("probe_f") else np.abs(ref).max()
        if peak < 1e-9 or (name == "x" and axis == 1):  # x under a lateral pulse: second order, under 0.03 mm
            continue
        k = names.index(name)
        out[name] = (100 * np.abs(y_lin[k] - ref).max() / peak, 100 * np.abs(y_red[k] - ref).max() / peak, peak)
    return out


def main() -> int:
    import control

    print("## Linear against nonlinear: largest error, % of the peak response (full model / reduced model)\n")
    print("| tow | pulse | " + " | ".join(OUTPUTS) + " |")
    print("|---|---|" + "---|" * len(OUTPUTS))
    for speed, castor in ((0.2, "free"), (-0.2, "free"), (0.1, "free"), (0.2, "locked")):
        for axis, label in ((1, "lateral"), (0, "fore-aft")):
            e = pulse_errors(speed, castor, axis)
            cells = [f"{e[n][0]:.1f} / {e[n][1]:.1f}" if n in e else "-" for n in OUTPUTS]
            print(f"| {speed:+.1f} m/s, castor {castor} | {label} | " + " | ".join(cells) + " |")
    a = load_aircraft()
    lever = float(np.mean([t.position[0] for t in a.tires if not t.on_castor])) - a.probe_position[0]
    print(f"\n## Tow eigenvalue against V / l, l = {lever:.2f} m\n")
    print("| V (m/s) | V / l (1/s) | eigenvalue (1/s) | error |")
    print("|---|---|---|---|")
    for v in (0.05, 0.1, 0.15, 0.2, 0.25, -0.1, -0.2):
        lam = np.linalg.eigvals(np.asarray(heliman_env.linearize(v).A))
        near = lam[np.argmin(np.abs(lam - v / lever))].real
        print(f"| {v:+.2f} | {v / lever:+.4f} | {near:+.4f} | {100 * (near / (v / lever) - 1):+.1f} % |")
    lu = Plant(load_aircraft(), load_deck()).tire_properties["unyawed_relaxation_length"][0]
    print(f"\n## Reduced models (cutoff 5 rad/s); tire L_u main {lu[0]:.3f} m, tail {lu[2]:.3f} m\n")
    print("| model | states | kept eigenvalues | residualised | left out (uncontrollable) | PBH rank | "
          "rank of ctrb (full / reduced) |")
    print("|---|---|---|---|---|---|---|")
    for v, castor, rsd in ((0.2, "free", "velocity"), (-0.2, "free", "velocity"), (0.2, "locked", "velocity"),
                           (0.2, "free", "acceleration"), (0.0, "free", "velocity")):
        full = heliman_env.linearize(v, castor, rsd=rsd)
        red = heliman_env.reduce_model(full)
        A, B = np.asarray(red.system.A), np.asarray(red.system.B)
        n = A.shape[0]
        pbh = min(np.linalg.matrix_rank(np.hstack([lam * np.eye(n) - A, B]), tol=1e-8) for lam in np.linalg.eigvals(A))
        rank_full = np.linalg.matrix_rank(control.ctrb(full.A, full.B))
        rank_red = np.linalg.matrix_rank(control.ctrb(A, B))

        def fmt(values: np.ndarray) -> str:
            return ", ".join(f"{z.real:+.3f}" + (f"{z.imag:+.2f}j" if abs(z.imag) > 1e-6 else "")
                             for z in values if z.imag >= -1e-9) or "none"

        print(f"| {v:+.1f} m/s {castor}, {rsd} | {', '.join(red.coordinates)} | {fmt(red.kept)} | "
              f"{fmt(red.dropped)} | {fmt(red.uncontrollable)} | {pbh} of {n} | {rank_full} of {full.nstates} / "
              f"{rank_red} of {n} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
