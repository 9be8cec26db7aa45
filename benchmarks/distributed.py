"""Benchmark campaigns and training sweeps on Ray against the same work in one process (docs/distributed.md).

    python benchmarks/distributed.py                      # everything (about an hour on a loaded 2-core machine)
    python benchmarks/distributed.py --parts overhead,ab  # some parts: overhead, ab, ab_free, campaign, sweep

Parts, each on one local Ray instance of --cpus CPUs (default 2) started once:

- overhead: Ray's start-up, the round trip of an empty task (one at a time, and many in flight), and the
  cost of a bench batch as a Ray task over the same batch in this process (one episode of PID on the
  calm straighten suite: env and controller made, episode played, its result sent back), and the CPU
  that Ray's own processes use while idle.
- ab: a smaller campaign (one controller on every task and condition) run serially and on Ray in
  alternation, --ab-rounds times, so both see the same background load: the ratio of each pair.
  ab_free: the same, each round started only once the capacity (below) reaches --min-capacity.
- campaign: the leaderboard campaign (5 controllers x 3 tasks x 3 conditions, 100 episodes each, with
  plots) serially, then on Ray; the episodes.csv of every run compared byte for byte.
- sweep: a 4-seed train.py sweep with a tiny budget, serially and as Ray Tune trials (one CPU each); then
  the first trial's policy benched serially and on Ray (episodes.csv compared: torch in a worker).

The machine's load average and its capacity (the work of two busy processes side by side over one alone:
2.0 on two free cores) are recorded with the timings; results go to benchmarks/results/distributed.json.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from heliman_env.bench.campaign import BenchJob, execute_batch, jobs_from_product, run_campaign  # noqa: E402
from heliman_env.bench.distributed import connect  # noqa: E402
from heliman_env.bench.suite import DEFAULT_VERSION, tasks  # noqa: E402
from heliman_env.io import write_json  # noqa: E402

LEADERBOARD = ("pid", "lqr", "operator", "zero", "random")
SWEEP_CONFIG = """
[ppo]
n_steps = 256
batch_size = 256
n_epochs = 2
net_arch = [32, 32]
[eval]
freq = 2048
episodes = 4
[checkpoint]
freq = 4096
"""


def load() -> float:
    """The 1-minute load average (runnable processes; 2 = both cores busy)."""
    return round(os.getloadavg()[0], 2)


BUSY = ("import time\nt = time.perf_counter(); n = 0\nwhile time.perf_counter() - t < {s}:\n"
        "    n += sum(range(1000))\nprint(n)")


def capacity(seconds: float = 3.0) -> float:
    """The parallelism the machine gives right now: the work of two busy processes side by side over that
    of one alone (2.0 on two idle cores; about 1.0 when other jobs leave the equivalent of one core)."""
    import subprocess

    code = BUSY.format(s=seconds)

    def run(n: int) -> float:
        procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(n)]
        return sum(float(p.communicate()[0]) for p in procs)

    return round(run(2) / run(1), 2)


def timed(fn: Any) -> tuple[float, Any]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def part_overhead(ray: Any, n: int = 200) -> dict[str, Any]:
    @ray.remote(num_cpus=1)
    def noop(x: int) -> int:
        return x

    ray.get([noop.remote(0) for _ in range(4)])  # workers up
    t, _ = timed(lambda: [ray.get(noop.remote(k)) for k in range(n)])
    serial_rt = t / n
    t, _ = timed(lambda: ray.get([noop.remote(k) for k in range(n)]))
    pipelined = t / n
    job = BenchJob("pid", "straighten", "calm", episodes=1)
    first, seeds, n_envs = job.batches()[0]
    batch = ray.remote(num_cpus=1)(execute_batch)
    ray.get([batch.remote(job, first, seeds, n_envs, True) for _ in range(2)])  # both workers warm
    execute_batch(job, first, seeds, n_envs, True)  # warm here too
    local, remote = [], []
    for _ in range(5):  # alternated, so both see the same load
        local.append(timed(lambda: execute_batch(job, first, seeds, n_envs, True))[0])
        remote.append(timed(lambda: ray.get(batch.remote(job, first, seeds, n_envs, True)))[0])
    return {"empty_task_round_trip_ms": 1e3 * serial_rt, "empty_task_pipelined_ms": 1e3 * pipelined,
            "batch_local_s": statistics.median(local), "batch_ray_s": statistics.median(remote),
            "batch_overhead_ms": 1e3 * (statistics.median(remote) - statistics.median(local)),
            "batch": "1 episode of pid on straighten/calm (env and controller made, played, result returned)",
            "load": load()}


def _campaign(jobs: list[BenchJob], out: Path, ray_address: str | None, plots: bool = True) -> dict[str, Any]:
    shutil.rmtree(out, ignore_errors=True)
    before = load()
    wall, summaries = timed(lambda: run_campaign(jobs, out, plots=plots, ray_address=ray_address,
                                                 echo=lambda _m: None))
    compute = sum(s["wall_time_s"] for s in summaries)
    return {"wall_s": wall, "compute_s": compute, "runs": len(summaries), "load_before": before, "load_after": load()}


def same_episodes(a: Path, b: Path, jobs: list[BenchJob]) -> list[str]:
    """The runs whose episodes.csv differ between two campaign folders."""
    return [j.name for j in jobs if (a / j.name / "episodes.csv").read_bytes() != (b / j.name / "episodes.csv")
            .read_bytes()]


def ray_idle_cpu(seconds: float = 20.0) -> float:
    """CPU time that Ray's own processes (raylet, GCS, agents, idle workers) use per second of wall time
    while nothing runs (Linux /proc)."""
    def ray_cpu() -> dict[str, float]:  # CPU seconds of each Ray process so far, by pid
        total: dict[str, float] = {}
        for d in Path("/proc").iterdir():
            if not d.name.isdigit():
                continue
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ")
                if b"ray" not in cmd or b"benchmarks/distributed.py" in cmd:
                    continue
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
                total[d.name] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
            except OSError:
                continue
        return total

    c0 = ray_cpu()
    time.sleep(seconds)
    c1 = ray_cpu()  # processes that ended or started in between are left out (their share is unknown)
    return round(sum(c1[p] - c0[p] for p in c1.keys() & c0.keys()) / seconds, 3)


def wait_for_capacity(minimum: float, timeout: float) -> float:
    """Measure the capacity until it reaches minimum (or the timeout passes); the last reading."""
    deadline = time.monotonic() + timeout
    cap = capacity()
    while cap < minimum and time.monotonic() < deadline:
        time.sleep(20)
        cap = capacity()
    return cap


def part_ab(work: Path, rounds: int, min_capacity: float = 0.0, timeout: float = 0.0) -> dict[str, Any]:
    jobs = jobs_from_product(["pid"])  # 3 tasks x 3 conditions, 100 episodes each
    pairs = []
    for k in range(rounds):
        order = ("serial", "ray") if k % 2 == 0 else ("ray", "serial")
        res: dict[str, Any] = {"capacity_before": wait_for_capacity(min_capacity, timeout)}
        for mode in order:
            res[mode] = _campaign(jobs, work / f"ab_{mode}", None if mode == "serial" else "local")
        res["capacity_after"] = capacity()
        res["speedup"] = res["serial"]["wall_s"] / res["ray"]["wall_s"]
        res["differ"] = same_episodes(work / "ab_serial", work / "ab_ray", jobs)
        pairs.append(res)
        print(f"ab round {k + 1}: serial {res['serial']['wall_s']:.1f} s, ray {res['ray']['wall_s']:.1f} s, "
              f"speedup {res['speedup']:.2f} (load {res['serial']['load_before']}-{res['ray']['load_after']}, "
              f"capacity {res['capacity_before']}-{res['capacity_after']})", flush=True)
    return {"campaign": "pid x 3 tasks x 3 conditions x 100 episodes, plots", "rounds": pairs,
            "median_speedup": statistics.median(p["speedup"] for p in pairs), "min_capacity": min_capacity}


def part_campaign(work: Path) -> dict[str, Any]:
    jobs = [j for t in tasks(DEFAULT_VERSION) for j in jobs_from_product(list(LEADERBOARD), [t])]
    cap = [capacity()]
    serial = _campaign(jobs, work / "lb_serial", None)
    cap.append(capacity())
    print(f"leaderboard serial: {serial['wall_s']:.0f} s (load {serial['load_before']}-{serial['load_after']})",
          flush=True)
    ray = _campaign(jobs, work / "lb_ray", "local")
    cap.append(capacity())
    print(f"leaderboard ray: {ray['wall_s']:.0f} s (load {ray['load_before']}-{ray['load_after']}, capacity {cap})",
          flush=True)
    return {"campaign": "leaderboard: 5 controllers x 3 tasks x 3 conditions x 100 episodes, plots", "serial": serial,
            "capacity": cap,
            "ray": ray, "speedup": serial["wall_s"] / ray["wall_s"], "differ": same_episodes(work / "lb_serial",
                                                                                           work / "lb_ray", jobs)}


def part_sweep(work: Path, steps: int) -> dict[str, Any]:
    import subprocess

    cfg = work / "sweep_config.toml"
    cfg.parent.mkdir(parents=True, exist_ok=True)
    cfg.write_text(SWEEP_CONFIG)
    out = {}
    for mode in ("serial", "ray"):
        folder = work / f"sweep_{mode}"
        shutil.rmtree(folder, ignore_errors=True)
        cmd = [sys.executable, str(ROOT / "train.py"), "--task", "traverse", "--total-timesteps", str(steps),
               "--n-envs", "4", "--seeds", "0-3", "--config", str(cfg), "--eval-episodes", "10", "--out", str(folder),
               *(["--ray", "--ray-cpus", "2"] if mode == "ray" else [])]
        before, cap = load(), capacity()
        wall, proc = timed(lambda cmd=cmd: subprocess.run(cmd, capture_output=True, text=True))
        if proc.returncode != 0:
            raise RuntimeError(f"sweep ({mode}) failed: {proc.stderr[-2000:]}")
        trials = [json.loads((d / "timing.json").read_text())["wall_s"] for d in sorted((folder / "runs").iterdir())]
        out[mode] = {"wall_s": wall, "trial_training_wall_s": trials, "load_before": before, "load_after": load(),
                     "capacity_before": cap}
        print(f"sweep {mode}: {wall:.0f} s (load {before}-{load()})", flush=True)
    out["speedup"] = out["serial"]["wall_s"] / out["ray"]["wall_s"]
    out["sweep"] = f"train.py --seeds 0-3, {steps} env steps each (4 envs), 10-episode final evaluation"
    run = work / "sweep_serial" / "runs" / "traverse-seed0"
    same = []
    for mode in ("serial", "ray"):
        dest = work / f"ppo_bench_{mode}"
        shutil.rmtree(dest, ignore_errors=True)
        cmd = [sys.executable, "-m", "heliman_env.cli", "bench", "--task", "traverse", "--controller", f"ppo:{run}",
               "--episodes", "20", "--batch-size", "10", "--no-plot", "--no-progress", "--out", str(dest),
               *(["--ray", "--ray-cpus", "2"] if mode == "ray" else [])]
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        same.append((dest / "episodes.csv").read_bytes())
    out["ppo_bench_episodes_identical"] = same[0] == same[1]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parts", default="overhead,ab,campaign,sweep")
    ap.add_argument("--cpus", type=int, default=2, help="CPUs of the local Ray instance")
    ap.add_argument("--ab-rounds", type=int, default=3)
    ap.add_argument("--sweep-steps", type=int, default=8192)
    ap.add_argument("--min-capacity", type=float, default=1.8, help="ab_free: start a round at this capacity")
    ap.add_argument("--capacity-timeout", type=float, default=600, help="ab_free: longest wait per round, s")
    ap.add_argument("--work", default=str(ROOT / "runs" / "bench-distributed"), help="scratch folder")
    ap.add_argument("--results", default=str(ROOT / "benchmarks" / "results" / "distributed.json"))
    args = ap.parse_args(argv)
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    work = Path(args.work)
    results: dict[str, Any] = {"cpus": args.cpus, "machine_cores": os.cpu_count(), "load_start": load(),
                               "capacity_start": capacity()}
    init_wall, (ray, _) = timed(lambda: connect("local", args.cpus))
    results["ray_init_s"] = init_wall
    try:
        if "overhead" in parts:
            results["overhead"] = {**part_overhead(ray), "ray_idle_cpu_per_s": ray_idle_cpu()}
            print(json.dumps(results["overhead"], indent=1), flush=True)
        if "ab" in parts:
            results["ab"] = part_ab(work, args.ab_rounds)
        if "ab_free" in parts:  # rounds that start only when two cores are free
            results["ab_free"] = part_ab(work, args.ab_rounds, args.min_capacity, args.capacity_timeout)
        if "campaign" in parts:
            results["campaign"] = part_campaign(work)
    finally:
        ray.shutdown()
    if "sweep" in parts:  # its own processes (train.py starts its Ray instance)
        results["sweep"] = part_sweep(work, args.sweep_steps)
    results["load_end"] = load()
    write_json(Path(args.results), results)
    print(f"wrote {args.results}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
