"""`heliman speed`: how fast the compiled plant runs on this machine.

Figures (printed as a table, and written as JSON with --json):
  1. microseconds per aircraft per RK4 step of the full model for several batch sizes N, serial and with
     two threads (`numba.set_num_threads(2)`), the best of several repeats of `plant.step(n_substeps)`
     calls after a warm-up;
  2. simulated seconds per wall second per core at the default step (serial);
  3. the same step interpreted (NUMBA_DISABLE_JIT=1, in a subprocess) and the compiled/interpreted ratio;
  4. start-up of a new process without and with numba's on-disk cache (import, first `plant.step(1)`);
  5. peak resident memory of a process stepping N = 4096 aircraft, less that of an import-only process
     (see `_peak_rss_mb` for why Linux reads VmHWM rather than ru_maxrss);
  6. environment steps per second (HeliMan/Traverse-v1, control period 0.1 s and step 0.01 s):
     the single env through gym.make, the native vector env for several N, Gymnasium's SyncVectorEnv of
     single envs, AsyncVectorEnv with 2 workers, and the peak memory of a native env with N = 1024;
  7. the integrators side by side (model/plant.py INTEGRATORS): plant time per simulated second per aircraft,
     serial, of rk4 at 0.01 s and of the adaptive integrator at its step, N = 1 and 256, their ratio, and the
     adaptive one's derivative evaluations per simulated second (rk4: 400), on the representative tow and
     under random commands (claw velocities, float and castor lock drawn anew every 0.5 s, as an untrained
     policy explores). The two are timed in alternating repeats in one process, from the same snapshot
     (`--integrators` runs this figure alone).

The state timed is a representative tow: the RSD traversing the aircraft aft (tail first) along the
track at 0.25 m/s with some lateral motion, the aircraft starting yawed and already moving, castor free
(it swings round to trail), tires, drag and probe on. Every repeat restores the same snapshot, so the tow
never reaches the RSD's travel limits.

`python -m heliman_env.speed --worker ...` is the subprocess side (interpreted run, start-up, memory).
Only the standard library is imported at module level, so a start-up worker's import time is the model's.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .model import Plant, PlantSnapshot

TOW_SPEED = 0.25  # m/s, RSD fore-aft speed (its maximum on the frigate deck), towing toward -x
TOW_START_X = 10.0  # m, c.m. start: 30 s of towing stays inside the RSD travel
LATERAL_SPEED = 0.04  # m/s, RSD lateral command (sign alternates across envs)
PRE_ROLL_STEPS = 200  # steps run before the snapshot, so the claw is at speed and the tires loaded
MAX_SIM_STEPS = 3000  # steps per timed repeat (30 s of towing stays inside the RSD travel)
SEED_ENVS = 16  # distinct initial conditions, tiled over the batch
N_SUBSTEPS = 20  # RK4 steps per plant.step call
THREADS = 2
MEMORY_N = 4096
TARGET_SERIAL_US_AT_256 = 3.0
TARGET_CACHED_START_S = 2.0
ENV_ID = "HeliMan/Traverse-v1"
ENV_CONTROL_PERIOD = 0.1  # s: the env figures at 10 RK4 steps per env step (comparable across releases)
ENV_MEMORY_N = 1024
TARGET_SINGLE_ENV = 5_000.0  # steps/s
TARGET_NATIVE_256 = 40_000.0  # env-steps/s
TARGET_NATIVE_OVER_SYNC_64 = 20.0

INTEGRATOR_N = (1, 256)
INTEGRATOR_CALL_S = 0.2  # simulated s per plant.step call in figure 7 (20 rk4 steps, 2 adaptive ones)
INTEGRATOR_TARGET_RATIO = 1.0 / 3.0  # issue 27: a third of rk4's plant time per simulated second
INTEGRATOR_WORKLOADS = ("tow", "random commands")
RANDOM_COMMAND_PERIOD = 0.5  # s: the shipped control period

FULL = {"n_values": (1, 16, 256, 4096), "repeat_s": 0.2, "per_n_s": 1.5, "min_repeats": 5,
        "interp_steps": 100, "interp_repeats": 3, "env_native": (1, 16, 64, 256, 1024), "env_sync": (16, 64),
        "env_s": 1.0, "integrator_sim_s": 30.0, "integrator_repeats": 5}
QUICK = {"n_values": (1, 256), "repeat_s": 0.02, "per_n_s": 0.1, "min_repeats": 2,
         "interp_steps": 20, "interp_repeats": 1, "env_native": (1, 16, 64), "env_sync": (16,), "env_s": 0.2,
         "integrator_sim_s": 2.0, "integrator_repeats": 2}

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------------------------------------ plant
def moving_plant(n: int, parallel: bool = False) -> tuple[Plant, PlantSnapshot]:
    """An n-env plant in the representative towing state, and the snapshot to restore it to."""
    import numpy as np

    from .model import Plant, load_aircraft, load_deck

    aircraft, deck = load_aircraft(), load_deck()
    m = min(n, SEED_ENVS)
    k = np.arange(m)
    sign = np.where(k % 2 == 0, 1.0, -1.0)
    seed = Plant(aircraft, deck, num_envs=m)
    seed.reset(x=TOW_START_X, heading=sign * (0.10 + 0.10 * k / max(m - 1, 1)),  # yawed 6-11 deg
               velocity=np.column_stack([np.full(m, -TOW_SPEED), 0.02 * sign]), yaw_rate=0.01 * sign,
               castor_mode=0)
    seed.set_rsd_velocity(-TOW_SPEED, LATERAL_SPEED * sign)
    seed.step(PRE_ROLL_STEPS)
    snap = seed.snapshot().tiled(n)
    plant = Plant(aircraft, deck, num_envs=n, parallel=parallel)
    plant.restore(snap)
    return plant, snap


def time_plant(plant: Plant, snap: PlantSnapshot, n_substeps: int, calls: int | None = None,
               repeats: int | None = None, repeat_s: float = 0.2, per_n_s: float = 1.5,
               min_repeats: int = 5) -> float:
    """Best time per aircraft per RK4 step, us, over repeats of `calls` plant.step(n_substeps) calls,
    each repeat from the snapshot. Unless given, calls and repeats are sized from a warm-up call: a
    repeat lasts about repeat_s (at most MAX_SIM_STEPS steps), all repeats about per_n_s."""

    plant.restore(snap)
    plant.step(n_substeps)  # warm-up (compiles or loads the kernel on first use)
    t = time.perf_counter()
    plant.step(n_substeps)
    per_call = max(time.perf_counter() - t, 1e-7)
    if calls is None:
        calls = int(min(max(repeat_s / per_call, 1), MAX_SIM_STEPS // n_substeps))
    if repeats is None:
        repeats = int(min(max(per_n_s / (calls * per_call), min_repeats), 200))
    best = math.inf
    for _ in range(repeats):
        plant.restore(snap)
        t = time.perf_counter()
        for _ in range(calls):
            plant.step(n_substeps)
        best = min(best, time.perf_counter() - t)
    if not plant.finite.all():
        raise RuntimeError(f"non-finite plant state after the timed run (N = {plant.num_envs})")
    return best / (calls * n_substeps * plant.num_envs) * 1e6


def measure_steps(n_values: tuple[int, ...], cfg: dict[str, Any], threads: int, out: Any) -> list[dict]:
    """Serial and threaded us per aircraft-step for each N, printing a table row as each is measured."""
    import numba

    from .model import DEFAULT_DT

    timing = {k: cfg[k] for k in ("repeat_s", "per_n_s", "min_repeats")}
    rows = []
    previous = numba.get_num_threads()
    try:
        for n in n_values:
            serial = time_plant(*moving_plant(n, parallel=False), N_SUBSTEPS, **timing)
            numba.set_num_threads(threads)
            threaded = time_plant(*moving_plant(n, parallel=True), N_SUBSTEPS, **timing)
            row = {"n": n, "serial_us": serial, "parallel_us": threaded, "speedup": serial / threaded,
                   "sim_s_per_wall_s_per_core": DEFAULT_DT / (serial * 1e-6)}
            rows.append(row)
            print(f"  {n:>6d}  {serial:>12.2f}  {threaded:>13.2f}  {row['speedup']:>8.2f}x"
                  f"  {row['sim_s_per_wall_s_per_core']:>16,.0f}", file=out, flush=True)
    finally:
        numba.set_num_threads(previous)
    return rows


def _random_commands(n: int, calls: int, seed: int = 0) -> Any:
    """(calls, n, 4) commands of the random workload: claw velocities within the RSD's speed limits, float and
    castor lock on or off, drawn anew every RANDOM_COMMAND_PERIOD (an untrained policy's exploration)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(-0.25, 0.25, (calls, n)), rng.uniform(-0.10, 0.10, (calls, n)),
                     rng.integers(0, 2, (calls, n)), rng.integers(0, 2, (calls, n))], axis=2)


def _integrator_time(plant: Plant, snap: PlantSnapshot, sim_s: float, commands: Any) -> tuple[float, float]:
    """Wall time of `sim_s` simulated s from the snapshot, s, and the adaptive integrator's derivative
    evaluations per simulated s (mean over the envs; 0 for rk4). commands None: the snapshot's held commands
    in calls of INTEGRATOR_CALL_S; else one call of RANDOM_COMMAND_PERIOD per row of commands."""
    import numpy as np

    period = INTEGRATOR_CALL_S if commands is None else RANDOM_COMMAND_PERIOD
    substeps = round(period / plant.dt)
    calls = max(1, round(sim_s / period)) if commands is None else len(commands)
    plant.restore(snap)
    before = plant.integrator_statistics["evaluations"].copy()
    t = time.perf_counter()
    for k in range(calls):
        if commands is not None:
            plant.set_rsd_velocity(commands[k, :, 0], commands[k, :, 1])
            plant.set_float(commands[k, :, 2] > 0.5)
            plant.set_castor_mode(commands[k, :, 3].astype(int))
        plant.step(substeps)
    wall = time.perf_counter() - t
    if not plant.finite.all():
        raise RuntimeError(f"non-finite plant state with the {plant.integrator} integrator (N = {plant.num_envs})")
    simulated = calls * substeps * plant.dt
    return wall / simulated, float(np.mean(plant.integrator_statistics["evaluations"] - before) / simulated)


def measure_integrators(cfg: dict[str, Any], out: Any) -> dict[str, Any]:
    """Figure 7: plant time per simulated second per aircraft, serial, rk4 at its 0.01 s step against the
    adaptive integrator at its own step, best of alternating repeats from the same snapshot over
    cfg["integrator_sim_s"] simulated s: on the representative tow (the target's workload) and under random
    commands every 0.5 s (the same draws for both)."""
    from .model import INTEGRATORS, Plant

    rows = []
    for workload in INTEGRATOR_WORKLOADS:
        for n in INTEGRATOR_N:
            seed, snap = moving_plant(n)
            commands = None
            if workload == "random commands":
                commands = _random_commands(n, max(1, round(cfg["integrator_sim_s"] / RANDOM_COMMAND_PERIOD)))
            plants = {name: Plant(seed.aircraft, seed.deck, num_envs=n, integrator=name)
                      for name in ("rk4", "adaptive")}
            best = {name: math.inf for name in plants}
            evaluations = math.nan
            for repeat in range(cfg["integrator_repeats"] + 1):  # the first round warms up (compiles or loads)
                for name, plant in plants.items():
                    wall_per_s, per_s = _integrator_time(plant, snap, cfg["integrator_sim_s"], commands)
                    if repeat > 0:
                        best[name] = min(best[name], wall_per_s / n * 1e6)
                    if name == "adaptive":
                        evaluations = per_s
            row = {"workload": workload, "n": n, "rk4_dt_s": plants["rk4"].dt, "adaptive_dt_s": plants["adaptive"].dt,
                   "rk4_us_per_sim_s": best["rk4"], "adaptive_us_per_sim_s": best["adaptive"],
                   "ratio": best["adaptive"] / best["rk4"], "adaptive_evaluations_per_sim_s": evaluations,
                   "rk4_evaluations_per_sim_s": 4.0 / plants["rk4"].dt}
            rows.append(row)
            print(f"  {workload:<16} {n:>6d}  {row['rk4_us_per_sim_s']:>14.1f}  {row['adaptive_us_per_sim_s']:>19.1f}  "
                  f"{row['ratio']:>7.3f}  {evaluations:>10.0f}", file=out, flush=True)
    ratios = [r["ratio"] for r in rows if r["workload"] == INTEGRATOR_WORKLOADS[0]]
    print(f"  target adaptive / rk4 <= {INTEGRATOR_TARGET_RATIO:.3f} on the tow at N = "
          f"{', '.join(map(str, INTEGRATOR_N))}: {', '.join(f'{r:.3f}' for r in ratios)} "
          f"({_fmt_status(max(ratios) <= INTEGRATOR_TARGET_RATIO)})", file=out)
    return {"rows": rows, "target_ratio": INTEGRATOR_TARGET_RATIO, "simulated_s": cfg["integrator_sim_s"],
            "repeats": cfg["integrator_repeats"], "adaptive_default_dt_s": INTEGRATORS["adaptive"].default_dt}


def print_integrator_header(out: Any) -> None:
    print("\n7. Integrators side by side: us of plant time per simulated second per aircraft, serial; the "
          "representative tow, and random commands every 0.5 s", file=out)
    print(f"  {'workload':<16} {'N':>6}  {'rk4, dt 0.01 s':>14}  {'adaptive, dt 0.1 s':>19}  {'ratio':>7}  "
          f"{'evals/s':>10}", file=out, flush=True)


# ------------------------------------------------------------------------------------------------ workers
def _worker_env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)  # keeps OPENBLAS_CORETYPE and friends
    env.pop("NUMBA_DISABLE_JIT", None)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(PACKAGE_ROOT), env.get("PYTHONPATH")) if p)
    env.update(extra)
    return env


def run_worker(args: list[str], **extra_env: str) -> dict[str, Any]:
    """Run `python -m heliman_env.speed --worker ...` in a new process; its last stdout line is JSON."""
    cmd = [sys.executable, "-m", "heliman_env.speed", "--worker", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_worker_env(**extra_env), timeout=600)
    if proc.returncode != 0 or not proc.stdout.strip():
        tail = "\n".join(proc.stderr.strip().splitlines()[-8:])
        raise RuntimeError(f"speed worker {' '.join(args)} failed (exit {proc.returncode}):\n{tail}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def measure_startup() -> dict[str, float]:
    """Import and first plant.step(1) times of new processes: fresh numba cache, then the same cache."""
    with tempfile.TemporaryDirectory(prefix="heliman-numba-cache-") as cache:
        fig = {}
        for label in ("uncached", "cached"):
            r = run_worker(["startup", repr(time.time())], NUMBA_CACHE_DIR=cache)
            fig[f"{label}_import_s"] = r["import_s"]
            fig[f"{label}_first_step_s"] = r["first_step_s"]
    return fig


def measure_memory(n: int) -> dict[str, float]:
    """Peak RSS of a process stepping n aircraft, less that of a process that only imports, MB."""
    base = run_worker(["memory", "0"])
    peak = run_worker(["memory", str(n)])
    return {"n": n, "baseline_mb": base["peak_rss_mb"], "peak_mb": peak["peak_rss_mb"],
            "delta_mb": peak["peak_rss_mb"] - base["peak_rss_mb"], "arrays_mb": peak["arrays_mb"],
            "source": peak["source"]}


def _peak_rss_mb() -> tuple[float, str]:
    """Peak resident memory of this process, MB, and where it was read.

    On Linux ru_maxrss is not this process's own: exec() carries over the high-water mark of the address
    space it replaces, which for a subprocess of the (large) benchmark process is the parent's. VmHWM in
    /proc/self/status is the peak of this process's own address space, so it is used where it exists."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 2**10, "VmHWM"
    except OSError:
        pass
    import resource

    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return (rss / 2**20 if sys.platform == "darwin" else rss / 2**10), "ru_maxrss"  # bytes on macOS, else KiB


def worker_main(argv: list[str]) -> int:
    """Subprocess side: print one JSON line with the figure asked for."""
    kind, rest = argv[0], argv[1:]
    if kind == "startup":  # rest: launch time (time.time() of the parent just before it started us)
        t0 = float(rest[0])
        from .model import Plant, load_aircraft, load_deck

        t_import = time.time() - t0
        Plant(load_aircraft(), load_deck(), num_envs=1).step(1)
        result = {"import_s": t_import, "first_step_s": time.time() - t0}
    elif kind == "memory":  # rest: N (0: import only)
        import numpy as np

        from . import model  # noqa: F401

        n = int(rest[0])
        arrays = 0.0
        if n > 0:
            plant, _ = moving_plant(n)
            plant.step(N_SUBSTEPS)
            arrays = sum(v.nbytes for v in vars(plant).values() if isinstance(v, np.ndarray)) / 2**20
        peak, source = _peak_rss_mb()
        result = {"peak_rss_mb": peak, "source": source, "arrays_mb": arrays}
    elif kind == "interpreted":  # rest: N, steps, repeats (run with NUMBA_DISABLE_JIT=1)
        from numba import config

        n, steps, repeats = (int(v) for v in rest)
        substeps = max(1, min(10, steps))
        us = time_plant(*moving_plant(n), substeps, calls=max(1, steps // substeps), repeats=repeats)
        result = {"us_per_step": us, "jit_disabled": bool(config.DISABLE_JIT)}
    elif kind == "envmemory":  # rest: N
        import gymnasium as gym
        import numpy as np

        import heliman_env  # noqa: F401

        n = int(rest[0])
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                            control_period=ENV_CONTROL_PERIOD)
        venv.reset(seed=0)
        actions = np.tile(np.array([1.0, 0.2, -1.0, -1.0], dtype=np.float32), (n, 1))
        for _ in range(20):
            venv.step(actions)
        peak, source = _peak_rss_mb()
        result = {"peak_rss_mb": peak, "source": source}
    else:
        raise SystemExit(f"unknown speed worker {kind!r}")
    print(json.dumps(result))
    return 0


def measure_interpreted(n: int, steps: int, repeats: int) -> dict[str, Any]:
    r = run_worker(["interpreted", str(n), str(steps), str(repeats)], NUMBA_DISABLE_JIT="1")
    if not r["jit_disabled"]:
        raise RuntimeError("the interpreted worker ran with the JIT enabled")
    return {"n": n, "steps": steps, "us_per_step": r["us_per_step"]}


# ------------------------------------------------------------------------------------------------ envs
def _env_rate(step, n_envs: int, seconds: float, min_calls: int = 5) -> float:
    """Env-steps per second of `step()` (one call advances n_envs envs), best of three timed blocks."""
    for _ in range(3):
        step()  # warm-up
    calls = min_calls
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(calls):
            step()
        elapsed = time.perf_counter() - t0
        best = max(best, calls * n_envs / elapsed)
        calls = max(min_calls, int(calls * seconds / 3 / max(elapsed, 1e-9)))
    return best


def measure_envs(cfg: dict[str, Any]) -> dict[str, Any]:
    """Steps per second of the single env, native vector env, Sync and Async vector envs."""
    import gymnasium as gym
    import numpy as np

    import heliman_env  # noqa: F401  (registers the ids)

    action = np.array([1.0, 0.2, -1.0, -1.0], dtype=np.float32)  # tow, some lateral, no float, no steer

    def single_stepper() -> Any:
        env = gym.make(ENV_ID, control_period=ENV_CONTROL_PERIOD)
        env.reset(seed=0)

        def step() -> None:
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()

        return step

    def vector_stepper(venv: Any, n: int) -> Any:
        venv.reset(seed=0)
        actions = np.tile(action, (n, 1))

        def step() -> None:
            venv.step(actions)

        return step

    seconds = cfg["env_s"]
    fig: dict[str, Any] = {"env_id": ENV_ID, "single": _env_rate(single_stepper(), 1, seconds), "native": {},
                           "sync": {}}
    fig["native_2_threads"] = {}
    for n in cfg["env_native"]:
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                            control_period=ENV_CONTROL_PERIOD)
        fig["native"][n] = _env_rate(vector_stepper(venv, n), n, seconds)
        venv.close()
        if n >= 64:
            venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", parallel=True,
                                control_period=ENV_CONTROL_PERIOD)
            fig["native_2_threads"][n] = _env_rate(vector_stepper(venv, n), n, seconds)
            venv.close()
    for n in cfg["env_sync"]:
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync", control_period=ENV_CONTROL_PERIOD)
        fig["sync"][n] = _env_rate(vector_stepper(venv, n), n, seconds)
        venv.close()
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="async", control_period=ENV_CONTROL_PERIOD)
    fig["async_2_workers"] = _env_rate(vector_stepper(venv, 2), 2, seconds)
    venv.close()
    return fig


def measure_env_memory(n: int) -> dict[str, float]:
    base = run_worker(["memory", "0"])
    peak = run_worker(["envmemory", str(n)])
    return {"n": n, "peak_mb": peak["peak_rss_mb"], "delta_mb": peak["peak_rss_mb"] - base["peak_rss_mb"]}


# ------------------------------------------------------------------------------------------------ CLI
def _model_fingerprint() -> tuple[tuple[str, int, int], ...]:
    """Names, mtimes and sizes of the model sources: an edit during the run invalidates numba's cache."""
    return tuple((f.name, f.stat().st_mtime_ns, f.stat().st_size)
                 for f in sorted((Path(__file__).parent / "model").glob("*.py")))


def _fmt_status(met: bool) -> str:
    return "met" if met else "NOT met"


def run_speed(quick: bool = False, out: Any = None) -> dict[str, Any]:
    """Measure every figure, printing the table to `out` (stdout) as it goes; return them as a dict."""
    import numba
    import numpy as np

    from .model import DEFAULT_DT

    out = out or sys.stdout
    sources = _model_fingerprint()
    cfg = QUICK if quick else FULL
    threads = min(THREADS, numba.config.NUMBA_NUM_THREADS)
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    cpus = os.cpu_count() or 1
    env = {"python": platform.python_version(), "numba": numba.__version__, "numpy": np.__version__,
           "machine": platform.machine(), "cpus": cpus, "threads": threads,
           "load_average_1min": load[0]}
    print(f"heliman speed{' --quick' if quick else ''}: Python {env['python']}, numba {env['numba']}, "
          f"numpy {env['numpy']}, {cpus} CPUs, load average {load[0]:.2f}", file=out)
    print(f"Full model (tires, drag, probe), RSD tow at {TOW_SPEED} m/s with lateral motion, yawed start, "
          f"castor free; dt = {DEFAULT_DT} s, plant.step({N_SUBSTEPS}) calls, best of repeats", file=out)
    print("\n1-2. Microseconds per aircraft per RK4 step; simulated s per wall s per core (serial)", file=out)
    header = f"  {'N':>6}  {'serial us':>12}  {f'{threads}-thread us':>13}  {'speed-up':>9}"
    print(f"{header}  {'sim s/s/core':>16}", file=out, flush=True)
    rows = measure_steps(cfg["n_values"], cfg, threads, out)
    at_256 = next((r["serial_us"] for r in rows if r["n"] == 256), None)
    if at_256 is not None:
        print(f"  target <= {TARGET_SERIAL_US_AT_256:g} us serial at N = 256: {at_256:.2f} us "
              f"({_fmt_status(at_256 <= TARGET_SERIAL_US_AT_256)})", file=out)

    n_interp = 1
    interp = measure_interpreted(n_interp, cfg["interp_steps"], cfg["interp_repeats"])
    compiled = next(r["serial_us"] for r in rows if r["n"] == n_interp)
    interp["compiled_us_per_step"] = compiled
    interp["ratio"] = interp["us_per_step"] / compiled
    print(f"\n3. Interpreted (NUMBA_DISABLE_JIT=1, N = {n_interp}, {interp['steps']} steps): "
          f"{interp['us_per_step']:,.0f} us per aircraft-step; compiled ({compiled:.2f} us) is "
          f"{interp['ratio']:,.0f}x faster", file=out, flush=True)

    print(f"\n4. Start-up of a new process, from launch{'import':>18}   first plant.step(1)", file=out,
          flush=True)
    startup = measure_startup()
    compile_s = {}
    for label, text in (("uncached", "no cache (fresh NUMBA_CACHE_DIR)"), ("cached", "with that cache")):
        t_import, t_step = startup[f"{label}_import_s"], startup[f"{label}_first_step_s"]
        compile_s[label] = t_step - t_import
        print(f"  {text:<42}  {t_import:>6.2f} s  {t_step:>8.2f} s", file=out)
    cached = startup["cached_first_step_s"]
    print(f"  compile and first step: {compile_s['uncached']:.1f} s without the cache, "
          f"{compile_s['cached']:.2f} s with it; target cached start < {TARGET_CACHED_START_S:g} s: "
          f"{_fmt_status(cached < TARGET_CACHED_START_S)}", file=out, flush=True)

    memory = measure_memory(MEMORY_N)
    print(f"\n5. Peak memory at N = {MEMORY_N}: {memory['delta_mb']:.1f} MB over an import-only process "
          f"(peak RSS {memory['peak_mb']:.1f} MB vs {memory['baseline_mb']:.1f} MB, {memory['source']});\n"
          f"  plant arrays {memory['arrays_mb']:.1f} MB, the rest mostly the loaded kernels", file=out)
    print(f"\n6. Environment steps per second ({ENV_ID}, control period 0.1 s, {round(0.1 / DEFAULT_DT)} RK4 "
          "steps per env step)", file=out, flush=True)
    envs = measure_envs(cfg)
    print(f"  single env (gym.make)           {envs['single']:>10,.0f} steps/s   target >= "
          f"{TARGET_SINGLE_ENV:,.0f}: {_fmt_status(envs['single'] >= TARGET_SINGLE_ENV)}", file=out)
    for n, rate in envs["native"].items():
        threaded = envs["native_2_threads"].get(n)
        extra = f"   2 threads: {threaded:>10,.0f}" if threaded else ""
        print(f"  native vector env N = {n:<5}     {rate:>10,.0f} env-steps/s{extra}", file=out)
    for n, rate in envs["sync"].items():
        native = envs["native"].get(n)
        ok = native is not None and math.isfinite(native) and math.isfinite(rate) and native > 0 and rate > 0
        ratio = f"{native / rate:,.1f}x" if ok else "- (native or sync not timed at this N)"
        print(f"  SyncVectorEnv N = {n:<5}         {rate:>10,.0f} env-steps/s   native / sync = {ratio}",
              file=out)
    print(f"  AsyncVectorEnv, 2 workers       {envs['async_2_workers']:>10,.0f} env-steps/s", file=out)
    if 256 in envs["native"]:
        best = max(envs["native"][256], envs["native_2_threads"].get(256, 0.0))
        print(f"  target native >= {TARGET_NATIVE_256:,.0f} env-steps/s at N = 256 on 2 cores: {best:,.0f} "
              f"({_fmt_status(best >= TARGET_NATIVE_256)})", file=out)
    if 64 in envs["native"] and 64 in envs["sync"]:
        ratio = envs["native"][64] / envs["sync"][64]
        envs["native_over_sync_64"] = ratio
        print(f"  target native >= {TARGET_NATIVE_OVER_SYNC_64:g}x SyncVectorEnv at N = 64: {ratio:.1f}x "
              f"({_fmt_status(ratio >= TARGET_NATIVE_OVER_SYNC_64)})", file=out)
    n_mem = 64 if quick else ENV_MEMORY_N
    envs["memory"] = measure_env_memory(n_mem)
    print(f"  peak memory, native env N = {n_mem}: {envs['memory']['delta_mb']:.1f} MB over an import-only "
          f"process (peak RSS {envs['memory']['peak_mb']:.1f} MB)", file=out, flush=True)

    print_integrator_header(out)
    integrators = measure_integrators(cfg, out)

    changed = _model_fingerprint() != sources
    if changed:
        print("\nWarning: model sources changed during the run; the start-up and memory figures "
              "may include recompilation.", file=out)
    if load[0] > 0.5 * cpus:
        print(f"\nNote: the machine was busy (load average {load[0]:.2f} on {cpus} CPUs at the start); "
              "timings are noisy.", file=out)
    return {"quick": quick, "model_sources_changed": changed, "environment": env, "dt_s": DEFAULT_DT,
            "n_substeps": N_SUBSTEPS, "step": rows, "target_serial_us_at_256": TARGET_SERIAL_US_AT_256,
            "interpreted": interp, "startup": {**startup, "target_cached_s": TARGET_CACHED_START_S},
            "memory": memory, "envs": envs, "integrators": integrators}


def add_speed_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="fewer repetitions (smoke run)")
    p.add_argument("--json", default=None, help="also write the figures to this JSON file")
    p.add_argument("--integrators", action="store_true",
                   help="only figure 7: the integrators side by side (rk4 and adaptive)")


def run_integrators(quick: bool = False, out: Any = None) -> dict[str, Any]:
    """Figure 7 alone (`heliman speed --integrators`), with the machine's description."""
    import numba
    import numpy as np

    out = out or sys.stdout
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    env = {"python": platform.python_version(), "numba": numba.__version__, "numpy": np.__version__,
           "machine": platform.machine(), "cpus": os.cpu_count() or 1, "load_average_1min": load[0]}
    print(f"heliman speed --integrators{' --quick' if quick else ''}: Python {env['python']}, numba {env['numba']}, "
          f"{env['cpus']} CPUs, load average {load[0]:.2f}", file=out)
    print_integrator_header(out)
    figures = measure_integrators(QUICK if quick else FULL, out)
    return {"quick": quick, "environment": env, "integrators": figures}


def run_speed_cli(args: argparse.Namespace) -> int:
    """`heliman speed [--quick] [--json FILE]`."""
    if args.json:
        from .io import check_output_file

        check_output_file(args.json)  # before the benchmark, not after it
    try:
        if getattr(args, "integrators", False):
            figures = run_integrators(quick=bool(args.quick))
        else:
            figures = run_speed(quick=bool(args.quick))
    except RuntimeError as exc:
        print(f"heliman speed: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        from .io import write_json

        path = Path(args.json)
        write_json(path, figures)
        print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        sys.exit(worker_main(sys.argv[2:]))
    parser = argparse.ArgumentParser(prog="python -m heliman_env.speed", description="benchmark the plant and envs")
    add_speed_arguments(parser)
    sys.exit(run_speed_cli(parser.parse_args()))
