"""The MPC baseline's cost in real time: its solve time per step (one QP, one aircraft) at several control
periods, and the QP solvers compared on the same problems. Not a test (timings depend on the machine and
its load): the figures of docs/control.md come from

    python benchmarks/mpc_timing.py --json benchmarks/results/mpc_timing.json

Solve times: the MPC on the first `--episodes` scenarios of a suite (default traverse / windy) at each
control period (`--periods`, default 0.1, 0.25, 0.5 s), every QP timed (time.perf_counter around building
and solving it); median, 99th percentile and max per period.

Solvers: QPs recorded from an MPC run (traverse / windy, 0.1 s) solved by quadprog (what the MPC uses:
dense active set, the Hessian's Cholesky factor reused), OSQP (sparse ADMM, if installed; set up and
solved per QP, polished, tolerance 1e-6: the constraint rows change from step to step) and scipy's SLSQP
(scipy.optimize.minimize, the default method of python-control's control.optimal, which builds its
problems on it); and one
python-control `control.optimal.solve_ocp` on the discrete reduced model with the same horizon, cost
weights and input bounds (no state constraints: the simplest problem it would solve). Medians, and the
largest difference of each solver's first move from quadprog's.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from heliman_env.bench import run_bench  # noqa: E402


def solve_times(periods: list[float], episodes: int, task: str, suite: str) -> list[dict[str, Any]]:
    """The MPC's per-QP solve time statistics (ms) and its bench figures at each control period."""
    from baselines.mpc import MPCController

    rows = []
    for period in periods:
        ctrl = MPCController()
        r = run_bench(ctrl, task, suite, episodes=episodes, record_traces=False,
                      env_kwargs={"control_period": period})
        t = np.asarray(ctrl.solve_times) * 1e3
        s = r.summary
        rows.append({"control_period_s": period, "qps": int(t.size), "median_ms": float(np.median(t)),
                     "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max()),
                     "success_rate": s["success_rate"], "peak_probe_force_kN": s["peak_probe_force_kN"],
                     "task": task, "suite": suite, "episodes": episodes})
        print(f"T = {period:.2f} s: {t.size} QPs, median {np.median(t):.2f} ms, p99 {np.percentile(t, 99):.2f} ms, "
              f"max {t.max():.1f} ms; success {s['success_rate']:.0%}, peak {s['peak_probe_force_kN']:.1f} kN",
              flush=True)
    return rows


def record_qps(n_envs: int = 8, steps: int = 400, every: int = 20) -> list[tuple[Any, np.ndarray, np.ndarray,
                                                                                   np.ndarray]]:
    """(model, q, A, b) of QPs met by the MPC on traverse / windy (0.1 s), every `every` steps per env."""
    import gymnasium as gym

    import heliman_env  # noqa: F401
    from baselines.mpc import MPCController

    env = gym.make_vec("HeliMan/Traverse-v1", num_envs=n_envs, vectorization_mode="vector_entry_point",
                       disturbance="windy", autoreset_mode="same_step")
    ctrl = MPCController()
    ctrl.setup(env)
    obs, info = env.reset(seed=1_220_000)
    ctrl.reset(np.ones(n_envs, dtype=bool))
    out = []
    original = ctrl._solve

    def spy(i, model, v_ref, force_h, d, alpha, nominal):
        if step % every == 0:
            q, A, b = ctrl.build_qp(i, model, v_ref, force_h, d, alpha, nominal)
            out.append((model, q, A, b))
        return original(i, model, v_ref, force_h, d, alpha, nominal)

    ctrl._solve = spy
    for step in range(steps):  # noqa: B007  (the spy reads it)
        obs, _r, _te, _tr, info = env.step(ctrl(obs, info))
    env.close()
    return out


def _timed(fn: Any, repeat: int = 3) -> tuple[float, Any]:
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def compare_solvers(qps: list) -> dict[str, Any]:
    """Median solve time (ms, best of 3 per QP) and the largest first-move difference from quadprog."""
    import quadprog
    from scipy.optimize import minimize

    try:
        import osqp
        import scipy.sparse as sp
    except ImportError:
        osqp = None
    times: dict[str, list[float]] = {"quadprog": [], "osqp": [], "scipy_slsqp": []}
    diffs: dict[str, list[float]] = {"osqp": [], "scipy_slsqp": []}
    for model, q, A, b in qps:
        t, x_ref = _timed(lambda model=model, q=q, A=A, b=b: quadprog.solve_qp(model.G_factor, -q, -A.T, -b, 0,
                                                                                 True)[0])
        times["quadprog"].append(t)
        m = model.m
        if osqp is not None:
            P = sp.csc_matrix(np.triu(model.G))
            Ac = sp.csc_matrix(A)

            def run_osqp(P=P, Ac=Ac, q=q, b=b):
                solver = osqp.OSQP()
                solver.setup(P, q, Ac, np.full(len(b), -np.inf), b, verbose=False, eps_abs=1e-6, eps_rel=1e-6,
                             polish=True, max_iter=20000)
                return solver.solve().x

            t, x = _timed(run_osqp)
            times["osqp"].append(t)
            diffs["osqp"].append(float(np.abs(x[:m] - x_ref[:m]).max()))
        cons = {"type": "ineq", "fun": lambda x, A=A, b=b: b - A @ x, "jac": lambda x, A=A: -A}
        G = model.G

        def run_slsqp(G=G, q=q, cons=cons):
            return minimize(lambda v: 0.5 * v @ G @ v + q @ v, np.zeros(len(q)), jac=lambda v: G @ v + q,
                            constraints=[cons], method="SLSQP", options={"maxiter": 500, "ftol": 1e-10}).x

        t, x = _timed(run_slsqp, repeat=1)
        times["scipy_slsqp"].append(t)
        diffs["scipy_slsqp"].append(float(np.abs(x[:m] - x_ref[:m]).max()))
    out = {"qps": len(qps), "variables": len(qps[0][1]),
           "constraints_median": int(np.median([len(b) for *_, b in qps]))}
    for name, t in times.items():
        if t:
            out[f"{name}_median_ms"] = float(np.median(t) * 1e3)
            out[f"{name}_max_ms"] = float(np.max(t) * 1e3)
    for name, d in diffs.items():
        if d:
            out[f"{name}_max_first_move_difference_mps2"] = float(np.max(d))
    return out


def control_optimal_reference(qps: list) -> dict[str, Any]:
    """One python-control control.optimal.solve_ocp on the discrete reduced model of the first recorded QP:
    the same horizon (uniform block intervals), quadratic cost on the regulated outputs and accelerations,
    input bounds; its wall time."""
    import control
    import control.optimal as opt

    model = qps[0][0]
    s = model.red.system
    from baselines.mpc import MPCSettings

    st = MPCSettings()
    sysd = control.c2d(control.ss(s.A, s.B[:, :2], np.eye(s.nstates), np.zeros((s.nstates, 2))), st.block)
    Q = 1e-3 * np.eye(s.nstates)
    R = st.block * st.r_accel * np.eye(2)
    cost = opt.quadratic_cost(sysd, Q, R)
    bounds = opt.input_range_constraint(sysd, [-st.accel_x, -st.accel_y], [st.accel_x, st.accel_y])
    x0 = np.zeros(s.nstates)
    x0[list(s.state_labels).index("psi")] = 0.02
    timepts = np.arange(st.moves) * st.block
    t0 = time.perf_counter()
    res = opt.solve_ocp(sysd, timepts, x0, cost, [bounds])
    wall = time.perf_counter() - t0
    return {"control_optimal_solve_ms": wall * 1e3, "control_optimal_success": bool(res.success),
            "control_optimal_method": "scipy.optimize.minimize (SLSQP), shooting over the inputs"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="MPC solve times per control period and QP solvers compared")
    ap.add_argument("--periods", default="0.1,0.25,0.5", help="control periods, s")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--task", default="traverse")
    ap.add_argument("--suite", default="windy")
    ap.add_argument("--json", default=None, help="write the figures to this JSON file")
    args = ap.parse_args(argv)
    periods = [float(v) for v in args.periods.split(",") if v.strip()]
    result: dict[str, Any] = {"solve_times": solve_times(periods, args.episodes, args.task, args.suite)}
    qps = record_qps()
    result["solvers"] = compare_solvers(qps)
    result["solvers"].update(control_optimal_reference(qps))
    print(json.dumps(result["solvers"], indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
