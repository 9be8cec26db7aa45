"""Benchmark campaigns: many bench runs (controllers x tasks x conditions) in one call, in this process or
fanned out over a Ray cluster (`heliman bench --campaign FILE [--ray [ADDRESS]]`, docs/distributed.md).

A run (`BenchJob`) is split into the same batches as a local `heliman bench` run (runner.batch_plan);
each batch is a self-contained unit (runner.run_batch: its own env and controller), so it gives the same
episodes wherever it runs. A finished run's batches are assembled and its outputs rendered (episodes.csv,
summary.json, summary.md, plots: report.write_outputs) by one more unit, and the driver writes the files
into the run's folder (io.RunFolder). Serially, the same two functions run in this process; on Ray they
are Ray tasks of one CPU each, at most a few per CPU of the cluster in flight (so the rendering of a
finished run is not queued behind every remaining batch), the costliest batches first.

The campaign folder: one folder per run, `<controller>-<task>-<condition>` (as `heliman bench` names its
default output), plus campaign.json (the runs, done so far and their summaries, the executor; rewritten
after every run, so `--resume` skips what is done), summary.md (one row per run) and, with plots,
comparison.png (per task, grouped bars of the success rate and the peak probe force of each controller
under each condition).

A campaign file (TOML; every key optional but one of `controllers` or `[[run]]`):

    version = "v4"                            # suite version or a suite .toml file
    episodes = 100                            # scenarios per suite (default: all of the suite's)
    batch_size = 100                          # envs per batch (default 100)
    plots = true
    controllers = ["pid", "lqr"]              # registered names (ppo:RUN allowed; files are not)
    tasks = ["straighten", "traverse"]        # default: every task of the suite version
    suites = ["calm", "windy"]                # default: every condition of the suite version
    [options.lqr]                             # controller options by controller
    q_y = 2.0
    [[run]]                                   # single runs besides the product above
    controller = "ppo:agents/pretrained/traverse-residual"
    task = "traverse"
    suite = "windy"
"""

from __future__ import annotations

import errno
import json
import math
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .._version import __version__
from ..controllers import make_controller
from ..envs.registry import get_task
from ..errors import HeliManInputError, NonFiniteError, OutputExistsError
from ..io import RunFolder, atomic_file, write_json
from ..model.params import ParameterError, finite_number, integer, short_repr
from ..model.params.schema import key_text, read_json_file, read_toml_file
from .report import fmt, plot_campaign, write_outputs
from .runner import DEFAULT_BATCH, BatchResult, _nonfinite, assemble, batch_plan, bench_suite, run_batch
from .suite import DEFAULT_VERSION, conditions, tasks

CAMPAIGN_FILE = "campaign.json"
FILE_KEYS = ("version", "episodes", "batch_size", "plots", "controllers", "tasks", "suites", "options", "run")
RUN_KEYS = ("controller", "task", "suite", "episodes", "options")
IN_FLIGHT_PER_CPU = 2  # Ray tasks submitted per cluster CPU: enough to keep every worker busy
MAX_RUNS = 1000
"""Runs in one campaign: campaign.json and summary.md are rewritten after each (1000 runs: about 1 MB)."""


def safe_name(controller: str) -> str:
    """A controller spec as a folder name ('ppo:runs/a' -> 'ppo_runs_a'), as `heliman bench` names it."""
    return controller.replace(":", "_").replace("/", "_")


@dataclass(frozen=True)
class BenchJob:
    """One bench run of a campaign: a controller on one task and condition of a suite version."""

    controller: str
    task: str
    suite: str
    episodes: int | None = None  # None: every scenario of the suite
    version: str = DEFAULT_VERSION
    batch_size: int = DEFAULT_BATCH
    options: dict[str, Any] = field(default_factory=dict)
    allow_files: bool = False  # a path/to/file.py:Class controller: given on the command line only

    @property
    def name(self) -> str:
        return f"{safe_name(self.controller)}-{self.task}-{self.suite}"

    def record(self) -> dict[str, Any]:
        """The job as data (campaign.json; a resumed campaign skips a done job only if this is unchanged)."""
        d = asdict(self)
        d.pop("allow_files")
        return {"name": self.name, **d}

    def batches(self) -> list[tuple[int, list[int], int]]:
        """(first episode, seeds, envs) of each batch: the batches of a local run with this batch size."""
        seeds = bench_suite(self.task, self.suite, self.version).seeds(self.episodes)
        n_envs, firsts = batch_plan(len(seeds), self.batch_size)
        return [(first, seeds[first : first + n_envs], n_envs) for first in firsts]


# ---- the campaign file -------------------------------------------------------------------------------------


def _strings(data: dict[str, Any], key: str, src: str, default: list[str]) -> list[str]:
    value = data.get(key, default)
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ParameterError(f"{src}: {key} = {value!r}: expected a list of names")
    return list(value)


def jobs_from_product(controllers: Sequence[str], task_names: Sequence[str] | None = None,
                      suites: Sequence[str] | None = None, *, episodes: int | None = None,
                      version: str = DEFAULT_VERSION, batch_size: int = DEFAULT_BATCH,
                      options: dict[str, dict[str, Any]] | None = None, allow_files: bool = False) -> list[BenchJob]:
    """Every (controller, task, condition); tasks and conditions default to all of the suite version's."""
    task_names = list(task_names or tasks(version))
    suites = list(suites or conditions(version))
    options = options or {}
    return [BenchJob(c, t, s, episodes, str(version), batch_size, dict(options.get(c, {})), allow_files)
            for t in task_names for c in controllers for s in suites]


def load_campaign(path: str | Path) -> tuple[list[BenchJob], dict[str, Any]]:
    """The jobs of a campaign file and its settings (plots). Unknown keys and bad values are errors naming
    the file, the key and what is allowed; controller files (path/to/file.py:Class) are refused."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"--campaign {str(path)!r}: no such file")
    src = str(path)
    data = read_toml_file(path, "campaign file")  # UTF-8, size, nesting and syntax errors name the file
    unknown = sorted(set(data) - set(FILE_KEYS))
    if unknown:
        raise ParameterError(f"{src}: unknown key {unknown[0]!r}; allowed: {', '.join(FILE_KEYS)}")
    version = data.get("version", DEFAULT_VERSION)
    if not isinstance(version, str):
        raise ParameterError(f"{src}: version = {version!r}: expected a suite version name or a .toml path")
    episodes = data.get("episodes")
    batch_size = data.get("batch_size", DEFAULT_BATCH)
    for key, value in (("episodes", episodes), ("batch_size", batch_size)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
            raise ParameterError(f"{src}: {key} = {value!r}: expected a positive integer")
    plots = data.get("plots", True)
    if not isinstance(plots, bool):
        raise ParameterError(f"{src}: plots = {plots!r}: expected true or false")
    options = data.get("options", {})
    if not isinstance(options, dict) or not all(isinstance(v, dict) for v in options.values()):
        raise ParameterError(f"{src}: [options.NAME] must be tables of controller options")
    jobs: list[BenchJob] = []
    if "controllers" in data:
        controllers = _strings(data, "controllers", src, [])
        jobs += jobs_from_product(controllers, _strings(data, "tasks", src, tasks(version)),
                                  _strings(data, "suites", src, conditions(version)), episodes=episodes,
                                  version=version, batch_size=batch_size, options=options)
    elif "tasks" in data or "suites" in data:
        raise ParameterError(f"{src}: tasks and suites need a list of controllers")
    runs = data.get("run", [])
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        raise ParameterError(f"{src}: run must be an array of tables ([[run]])")
    for k, r in enumerate(runs):
        bad = sorted(set(r) - set(RUN_KEYS))
        if bad:
            raise ParameterError(f"{src}: [[run]] {k + 1}: unknown key {bad[0]!r}; allowed: {', '.join(RUN_KEYS)}")
        missing = [key for key in ("controller", "task", "suite") if not isinstance(r.get(key), str)]
        if missing:
            raise ParameterError(f"{src}: [[run]] {k + 1}: {missing[0]} must be given (a name)")
        run_options = r.get("options", options.get(r["controller"], {}))
        if not isinstance(run_options, dict):
            raise ParameterError(f"{src}: [[run]] {k + 1}: options = {short_repr(run_options)}: expected a table of "
                                 "controller options ({key = value, ...} or [run.options])")
        run_episodes = r.get("episodes", episodes)
        if run_episodes is not None and (isinstance(run_episodes, bool) or not isinstance(run_episodes, int)
                                         or run_episodes < 1):
            raise ParameterError(f"{src}: [[run]] {k + 1}: episodes = {short_repr(run_episodes)}: expected a "
                                 "positive integer")
        jobs.append(BenchJob(r["controller"], r["task"], r["suite"], run_episodes, version, batch_size,
                             dict(run_options)))
    if not jobs:
        raise ParameterError(f"{src}: no runs: give controllers = [...] or [[run]] tables")
    if len(jobs) > MAX_RUNS:
        raise ParameterError(f"{src}: {len(jobs)} runs: a campaign holds at most {MAX_RUNS} (split it into several "
                             "campaign files)")
    return jobs, {"plots": plots, "source": src}


def check_jobs(jobs: Sequence[BenchJob]) -> None:
    """Fail before any work on what would fail later: duplicate runs, unknown tasks, conditions or
    controllers, bad options, too many episodes (each controller is made once here, with its options)."""
    names: dict[str, BenchJob] = {}
    for job in jobs:
        if job.name in names:
            raise ParameterError(f"campaign: the run {job.name} is given twice")
        names[job.name] = job
        job.batches()  # the suite exists and has the episodes
        if job.controller.rpartition(":")[0].endswith(".py") and not job.allow_files:
            raise ParameterError(f"campaign: controller {job.controller!r}: a controller file is allowed on the "
                                 "command line only (--controller), not in a campaign file")
    made: set[tuple[str, str]] = set()
    for job in jobs:
        key = (job.controller, json.dumps(job.options, sort_keys=True, default=str))
        if key not in made:
            make_controller(job.controller, job.options, allow_files=job.allow_files)
            made.add(key)


# ---- the units of work (run in this process or as Ray tasks) ------------------------------------------------


def execute_batch(job: BenchJob, first: int, seeds: list[int], n_envs: int, traces: bool) -> BatchResult:
    """One batch of a job's run (the worst episode's trace kept, for the report)."""
    spec = bench_suite(job.task, job.suite, job.version)
    return run_batch(job.controller, spec, seeds, first, n_envs, options=dict(job.options), record_traces=traces,
                     worst_trace_only=True, allow_files=job.allow_files)


def render_job(job: BenchJob, plots: bool, *batches: BatchResult) -> tuple[dict[str, Any], dict[str, bytes]]:
    """The summary and the output files (name -> bytes) of a job from its batches: report.write_outputs into
    a scratch folder, read back, so the files are those of a local run."""
    result = assemble(bench_suite(job.task, job.suite, job.version), job.task, job.suite, list(batches))
    with tempfile.TemporaryDirectory(prefix="heliman-bench-") as scratch:
        write_outputs(Path(scratch), result, plots=plots)
        files = {p.name: p.read_bytes() for p in sorted(Path(scratch).iterdir()) if p.is_file()}
    return result.summary, files


def _cost(job: BenchJob, n_seeds: int) -> float:
    """Upper bound of a batch's simulated time (episodes x horizon, s): the costliest are started first."""
    return n_seeds * get_task(bench_suite(job.task, job.suite, job.version).env_id).episode_time


def _write(folder: RunFolder, files: dict[str, bytes]) -> None:
    """A job's files into its run folder, checked when the campaign started (a folder changed since is kept)."""
    with folder as staging:
        for name, data in files.items():
            (staging / name).write_bytes(data)


def run_jobs(jobs: Sequence[BenchJob], outs: Sequence[Path], *, plots: bool = True, force: bool = False,
             ray_address: str | None = None, ray_cpus: int | None = None,
             on_done: Callable[[int, dict[str, Any]], None] | None = None,
             folders: Sequence[RunFolder] | None = None) -> list[dict[str, Any]]:
    """Run the jobs, job k's outputs written to outs[k] (each folder as a whole, never over an existing one
    without force; `folders`: the RunFolders of outs, opened by the caller), serially in this process or,
    with ray_address ("local" or a cluster address), as Ray tasks. on_done(k, summary) is called as each
    job's folder is in place. Returns the summaries in order."""
    if len(jobs) != len(outs):
        raise RuntimeError("run_jobs: one output folder per job")
    if folders is None:  # an existing output is an error before any work
        folders = [RunFolder(out, force=force) for out in outs]
    summaries: list[dict[str, Any] | None] = [None] * len(jobs)

    def done(k: int, summary: dict[str, Any], files: dict[str, bytes]) -> None:
        _write(folders[k], files)
        summaries[k] = summary
        if on_done is not None:
            on_done(k, summary)

    if ray_address is None:
        for k, job in enumerate(jobs):
            plan = job.batches()
            batches = in_suite_order(job, [lambda j=job, b=b: execute_batch(j, *b, plots) for b in plan])
            done(k, *render_job(job, plots, *batches))
    else:
        _run_on_ray(jobs, plots, ray_address, ray_cpus, done)
    return [s for s in summaries if s is not None]


def in_suite_order(job: BenchJob, batches: Sequence[Callable[[], BatchResult]]) -> list[BatchResult]:
    """The results of a job's batches (each a call giving it, in suite order), as `run_bench` gives them: the
    first batch that went non-finite stops the job with a NonFiniteError carrying the episodes finished before
    it (those of the earlier batches and its own), wherever the batches ran."""
    results: list[BatchResult] = []
    for get in batches:
        try:
            results.append(get())
        except NonFiniteError as exc:
            earlier = [e for b in results for e in b.episodes]
            raise _nonfinite(earlier + exc.episodes, bench_suite(job.task, job.suite, job.version),
                             **exc.where) from None
    return results


def _run_on_ray(jobs: Sequence[BenchJob], plots: bool, address: str, cpus: int | None,
                done: Callable[[int, dict[str, Any], dict[str, bytes]], None]) -> None:
    from .distributed import cluster_cpus, connect, remote_cause

    def get(ref: Any) -> Any:
        """ray.get, a task's own input error (a run gone non-finite, ...) out of Ray's wrappers: one line,
        its attributes kept; any other error is a bug and keeps Ray's traceback."""
        try:
            return ray.get(ref)
        except Exception as exc:
            cause = remote_cause(exc)
            if isinstance(cause, HeliManInputError):
                raise cause from None
            raise

    ray, started = connect(address, cpus)
    try:
        batch_task = ray.remote(num_cpus=1)(execute_batch)
        render_task = ray.remote(num_cpus=1)(render_job)
        queue = sorted(((-_cost(job, len(seeds)), k, first, seeds, n) for k, job in enumerate(jobs)
                        for first, seeds, n in job.batches()), key=lambda u: (u[0], u[1], u[2]))
        left = {k: len(job.batches()) for k, job in enumerate(jobs)}
        refs: dict[int, list[Any]] = {k: [] for k in range(len(jobs))}
        window = max(2, IN_FLIGHT_PER_CPU * cluster_cpus(ray))
        pending: dict[Any, tuple[str, int]] = {}
        queue.reverse()  # pop() from the end: costliest first
        try:
            while queue or pending:
                while queue and len(pending) < window:
                    _, k, first, seeds, n = queue.pop()
                    ref = batch_task.remote(jobs[k], first, seeds, n, plots)
                    refs[k].append((first, ref))
                    pending[ref] = ("batch", k)
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    kind, k = pending.pop(ref)
                    if kind == "batch":
                        left[k] -= 1
                        if left[k] == 0:  # the batches go from the object store to the renderer, not through here
                            pending[render_task.remote(jobs[k], plots, *(r for _, r in refs[k]))] = ("render", k)
                    else:
                        try:
                            summary, files = get(ref)
                        except NonFiniteError:  # a batch went non-finite: what a local run keeps, in suite order
                            ordered = [r for _, r in sorted(refs[k], key=lambda u: u[0])]
                            in_suite_order(jobs[k], [lambda r=r: get(r) for r in ordered])
                            raise
                        refs[k] = []
                        done(k, summary, files)
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


# ---- a campaign folder -------------------------------------------------------------------------------------


def read_campaign(folder: str | Path) -> dict[str, Any]:
    """campaign.json of a campaign folder, checked: an object whose `jobs` is a list of runs, each an object
    with a plain `name`, `done` true or false and a `result` object or null (ParameterError naming the file
    and the entry otherwise)."""
    path = Path(folder) / CAMPAIGN_FILE
    if not path.is_file():
        raise ParameterError(f"{str(folder)!r} is not a campaign folder (no {CAMPAIGN_FILE})")
    record = read_json_file(path, "campaign record")
    if not isinstance(record, dict) or not isinstance(record.get("jobs"), list):
        raise ParameterError(f"{path}: not a campaign record (an object with a list of jobs): run the campaign "
                             "again with --force or another --out")
    for k, job in enumerate(record["jobs"]):
        name = job.get("name") if isinstance(job, dict) else None
        if (not isinstance(name, str) or name != Path(name).name or name in ("", ".", "..")
                or not isinstance(job.get("done", False), bool)
                or not isinstance(job.get("result"), (dict, type(None)))):
            raise ParameterError(f"{path}: jobs[{k}] = {short_repr(job)}: expected an object with a folder name, "
                                 "done = true or false and a result object or null")
        for key, value in (job.get("result") or {}).items():
            ok = (value is None or (isinstance(value, dict) and all(isinstance(n, str) and integer(c) is not None
                                                                    for n, c in value.items()))
                  if key == "failures" else value is None or finite_number(value) is not None)
            if not ok:
                raise ParameterError(f"{path}: jobs[{k}].result.{key_text(key)} = {short_repr(value)}: expected "
                                     + ("failure counts" if key == "failures" else "a number or null"))
    wall = record.get("wall_s", 0.0)
    if finite_number(wall) is None or wall < 0:
        raise ParameterError(f"{path}: wall_s = {short_repr(wall)}: expected seconds >= 0")
    return record


def campaign_summaries(folder: str | Path) -> list[dict[str, Any]]:
    """The summary.json of every done run of a campaign folder, in the campaign's order."""
    folder = Path(folder)
    out = []
    for job in read_campaign(folder)["jobs"]:
        path = folder / job["name"] / "summary.json"
        if job.get("done") and path.is_file():
            summary = read_json_file(path, "run summary")
            if not isinstance(summary, dict):
                raise ParameterError(f"{path}: not a run summary (a JSON object)")
            out.append(summary)
    return out


def campaign_markdown(record: dict[str, Any]) -> str:
    lines = [f"# Campaign: {record['source']}", "",
             f"{sum(j['done'] for j in record['jobs'])} of {len(record['jobs'])} runs done; executor: "
             f"{record['executor']}.", "",
             "| run | episodes | success | mean time (s) | peak probe force (kN) | failures | compute (s) |",
             "|---|---|---|---|---|---|---|"]
    for j in record["jobs"]:
        s = j.get("result") or {}
        fails = ", ".join(f"{k} {v}" for k, v in sorted((s.get("failures") or {}).items())) or "-"
        lines.append(f"| {j['name']} | {s.get('episodes', '-')} | {fmt(s.get('success_rate'), '{:.0%}')} | "
                     f"{fmt(s.get('mean_time_s'), '{:.1f}')} | {fmt(s.get('peak_probe_force_kN'), '{:.1f}')} | "
                     f"{fails if s else '-'} | {fmt(s.get('wall_time_s'), '{:.1f}')} |")
    return "\n".join(lines) + "\n"


RESULT_KEYS = ("episodes", "success_rate", "mean_time_s", "peak_probe_force_kN", "failures", "wall_time_s")


def run_campaign(jobs: Sequence[BenchJob], out: str | Path, *, source: str = "command line", plots: bool = True,
                 force: bool = False, resume: bool = False, ray_address: str | None = None,
                 ray_cpus: int | None = None, echo: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Run a campaign into the folder `out` (see the module docstring). An existing campaign folder is
    refused unless resume (skip the runs that campaign.json lists as done with the same settings and whose
    folder is there) or force (every run again, its folder replaced). Returns every run's summary."""
    check_jobs(jobs)
    out = Path(out)
    if resume and force:
        raise ParameterError("--resume and --force exclude each other")
    previous: dict[str, dict[str, Any]] = {}
    if (out / CAMPAIGN_FILE).is_file() and resume:
        previous = {j["name"]: j for j in read_campaign(out)["jobs"]}
    elif resume:
        raise ParameterError(f"--resume: {str(out)!r} has no {CAMPAIGN_FILE} to resume")
    elif out.exists() and any(out.iterdir()) and not force:
        raise OutputExistsError(errno.EEXIST, f"campaign folder {str(out)!r} exists and is not empty: use --resume to "
                                "finish it, --force to run it again, or another --out", str(out))
    records = []
    for job in jobs:
        old = previous.get(job.name)
        same = old is not None and {k: v for k, v in old.items() if k not in ("done", "result")} == job.record()
        records.append({**job.record(), "done": bool(same and old.get("done") and (out / job.name / "summary.json")
                                                      .is_file()), "result": old.get("result") if same else None})
    todo = [k for k, r in enumerate(records) if not r["done"]]
    executor = "serial (this process)" if ray_address is None else f"Ray ({ray_address})"
    record = {"source": source, "heliman_version": __version__, "executor": executor, "jobs": records}
    t0 = time.perf_counter()

    def save() -> None:
        record["wall_s"] = time.perf_counter() - t0 + record.get("previous_wall_s", 0.0)
        write_json(out / CAMPAIGN_FILE, record)
        with atomic_file(out / "summary.md") as tmp:
            tmp.write_text(campaign_markdown(record))

    if ray_address is not None:
        from .distributed import require_ray

        require_ray()  # without the extra: its one-line error before anything is written
    if previous:
        record["previous_wall_s"] = float(read_campaign(out).get("wall_s", 0.0))
        echo(f"resuming {out}: {len(jobs) - len(todo)} of {len(jobs)} runs done")
    out.mkdir(parents=True, exist_ok=True)
    save()

    def on_done(i: int, summary: dict[str, Any]) -> None:
        k = todo[i]
        records[k]["done"] = True
        records[k]["result"] = {key: summary.get(key) for key in RESULT_KEYS}
        save()
        wall = summary.get("wall_time_s") or math.nan
        echo(f"{jobs[k].controller:9s} {jobs[k].task:10s} {jobs[k].suite:9s} success {summary['success_rate']:5.0%}  "
             f"peak F {summary['peak_probe_force_kN']:5.1f} kN  ({wall:5.1f} s)  "
             f"[{sum(r['done'] for r in records)}/{len(records)}]")

    run_jobs([jobs[k] for k in todo], [out / jobs[k].name for k in todo], plots=plots, force=force or resume,
             ray_address=ray_address, ray_cpus=ray_cpus, on_done=on_done)
    save()
    if plots:  # the comparison of every run: success and peak force per controller and condition, per task
        plot_campaign(records, out / "comparison.png")
    return campaign_summaries(out)
