"""The benchmark leaderboard: every controller on every task and suite condition, written to
docs/benchmarks.md with plots in docs/img/.

    python benchmarks/leaderboard.py                       # run the whole campaign of suite v4 (long)
    python benchmarks/leaderboard.py --from-json           # regenerate the page from the stored results
    python benchmarks/leaderboard.py --controllers pid --tasks traverse --suites calm --episodes 20
    python benchmarks/leaderboard.py --ray                 # the same campaign on a local Ray instance
    python benchmarks/leaderboard.py --ray auto            # ... on the Ray cluster this node belongs to
    python benchmarks/leaderboard.py --from-campaign DIR   # the page from a finished campaign folder
    python benchmarks/leaderboard.py --write-campaign benchmarks/campaigns/leaderboard.toml   # the job list as a file
    python benchmarks/leaderboard.py --version v2 --from-json   # an earlier suite's page (docs/benchmarks_v2.md)

The leaderboard is a benchmark campaign (heliman_env/bench/campaign.py; benchmarks/campaigns/leaderboard.toml
is the same campaign as a file, for `heliman bench --campaign`, written by --write-campaign): each
(controller, task, condition) is one `heliman bench` run of the suite's scenarios (100 each) on the native
vector env, run serially or as Ray tasks. The controllers are CONTROLLERS on every task and the shipped
learned agents (agents/pretrained: `ppo:pretrained/NAME`) on the task their manifest names, where it is a
task of the suite's task version (`learned_agents`: the others are skipped with a note). The runs' full
outputs (episodes.csv, summary.json, summary.md, plots) go to runs/leaderboard/<controller>-<task>-<condition>/
(with the campaign's campaign.json); the summaries, each with its per-episode rows (EPISODE_ROW_COLUMNS), to
benchmarks/results/leaderboard_<version>.json (so the page and every statistic it computes from the episodes
can be regenerated without re-running); the page to docs/benchmarks.md.

The page of suite v4 and later ranks by safe success (docs/templates/benchmarks_v4.md; `page_values`): per
task one table of every controller x condition, sorted within a condition by the safe-success rate and then
the mean per-episode peak probe force, and one picture of safe success against that mean peak
(`plot_safe_success`). The pages of the suite versions v1-v3 are rendered by benchmarks/leaderboard_legacy.py
exactly as they were published (to docs/benchmarks_<version>.md unless --docs says otherwise).
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.policy import PRETRAINED  # noqa: E402
from benchmarks import leaderboard_legacy as legacy  # noqa: E402
from benchmarks import leaderboard_page as page  # noqa: E402
from benchmarks.leaderboard_page import (  # noqa: E402, F401  (the page's names, re-exported)
    CONTROLLERS,
    DOC_PLOTS,
    TEMPLATE,
    VERSION,
    find_summary,
    floor_cells,
    page_values,
    plot_safe_success,
    rank_key,
    ranked,
    ranking_table,
    table,
)
from benchmarks.leaderboard_template import (  # noqa: E402, F401  (the template helpers, re-exported)
    TemplateError,
    fill_template,
    lqr_report,
    pid_gains_text,
    placeholders,
    read_template,
)
from heliman_env.bench.campaign import BenchJob, jobs_from_product, read_campaign, run_campaign  # noqa: E402
from heliman_env.bench.suite import conditions, read_suite_file, tasks  # noqa: E402
from heliman_env.envs.registry import TASKS  # noqa: E402
from heliman_env.io import atomic_file  # noqa: E402

EPISODE_ROW_COLUMNS = (
    "episode", "seed", "success", "safe_success", "failure", "time_s", "peak_probe_force_kN", "floor_kN",
    "floor_forward_kN", "floor_aft_kN", "excess_kN", "episode_cost_s",
)  # fmt: skip
"""The per-episode columns the results file keeps of every run (episodes.csv's, and costs.csv's episode cost)."""


def is_legacy(version: str) -> bool:
    """Whether a suite version's page is one of the earlier layout (benchmarks/leaderboard_legacy.py)."""
    return str(version) in legacy.VERSIONS


def suite_tasks(version: str = VERSION) -> tuple[str, ...]:
    """The registered tasks that the suite version scores (the registry's, at the time of the call)."""
    return tuple(tasks(version)) if not is_legacy(version) else legacy.leaderboard_tasks()


def suite_conditions(version: str = VERSION) -> tuple[str, ...]:
    """The conditions of the suite version, in its file's order."""
    return tuple(conditions(version))


def leaderboard_tasks() -> tuple[str, ...]:
    """The tasks of the leaderboard's suite version."""
    return suite_tasks(VERSION)


# ---- the learned agents -------------------------------------------------------------------------------------


class LearnedAgent(NamedTuple):
    """A shipped policy that the suite scores: its folder's name, its controller string and its task."""

    name: str
    controller: str
    task: str
    env_id: str


def survey_agents(version: str = VERSION, folder: Path = PRETRAINED) -> tuple[list[LearnedAgent],
                                                                            list[tuple[str, str]]]:
    """The policy folders of `folder` (default agents/pretrained, as `ppo:pretrained/NAME`), in name order:
    those whose manifest names a task of the suite version's task version, each matched to that task, and
    (controller, reason) of the others (another task version, an unregistered task, no readable manifest)."""
    folder = Path(folder)
    if is_legacy(version) or not folder.is_dir():
        return [], []
    task_version = int(read_suite_file(version).get("task_version", 0))
    scored = suite_tasks(version)
    fits, skipped = [], []
    for d in sorted(p for p in folder.iterdir() if p.is_dir()):
        controller = f"ppo:pretrained/{d.name}" if folder.resolve() == PRETRAINED.resolve() else f"ppo:{d}"
        try:
            env_id = json.loads((d / "manifest.json").read_text())["env_id"]
            spec = TASKS.get(env_id)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            skipped.append((controller, f"no readable manifest.json naming its env_id ({type(exc).__name__}: {exc})"))
            continue
        if spec is None:
            skipped.append((controller, f"trained on {env_id}, which this release does not register"))
        elif spec.version != task_version or spec.name not in scored:
            skipped.append((controller, f"trained on {env_id} (task version {spec.version})"))
        else:
            fits.append(LearnedAgent(d.name, controller, spec.name, env_id))
    return fits, skipped


def learned_agents(version: str = VERSION, folder: Path = PRETRAINED,
                   note: Callable[[str], None] = print) -> list[LearnedAgent]:
    """The learned agents of the leaderboard (`survey_agents`); each policy folder that does not fit the suite
    version is skipped with a note (`note`, default print)."""
    fits, skipped = survey_agents(version, folder)
    if skipped:
        tv = read_suite_file(version).get("task_version", 0)
        for controller, reason in skipped:
            note(f"leaderboard: skipping {controller}: {reason}; suite {version} scores the tasks of version {tv} "
                 f"({', '.join(suite_tasks(version))})")
    return fits


# ---- the campaign -------------------------------------------------------------------------------------------


def leaderboard_jobs(controllers: Sequence[str], tasks: Sequence[str], suites: Sequence[str], episodes: int | None,
                     version: str, agents: Sequence[LearnedAgent] = ()) -> list[BenchJob]:
    """The campaign's runs: every (task, controller, suite), then each learned agent on its task's suites
    (the order of a campaign file's product and its [[run]] tables)."""
    jobs = [job for task in tasks for job in jobs_from_product(list(controllers), [task], list(suites),
                                                               episodes=episodes, version=version)]
    for agent in agents:
        if agent.task in tasks:
            jobs += jobs_from_product([agent.controller], [agent.task], list(suites), episodes=episodes,
                                      version=version)
    return jobs


def default_jobs(version: str = VERSION, note: Callable[[str], None] = print) -> list[BenchJob]:
    """The whole leaderboard of a suite version: CONTROLLERS x tasks x conditions and the learned agents."""
    controllers = CONTROLLERS if not is_legacy(version) else legacy.CONTROLLERS
    return leaderboard_jobs(controllers, suite_tasks(version), suite_conditions(version), None, version,
                            learned_agents(version, note=note))


def campaign_toml(version: str = VERSION, note: Callable[[str], None] = print) -> str:
    """The leaderboard as a campaign file (benchmarks/campaigns/leaderboard.toml)."""
    agents = learned_agents(version, note=note)
    _, skipped = survey_agents(version)
    lines = [
        "# The leaderboard of docs/benchmarks.md as a campaign file, written by",
        f"# `python benchmarks/leaderboard.py --write-campaign FILE` (suite {version}): every controller of",
        "# benchmarks/leaderboard.py (CONTROLLERS) on every task and condition of the suite, and each shipped",
        "# learned agent of agents/pretrained on the task its manifest names (tests/benchmarks/test_leaderboard.py",
        "# checks that this file is the leaderboard's job list: write it again when the shipped agents change).",
        "#",
        "#   heliman bench --campaign benchmarks/campaigns/leaderboard.toml --out runs/leaderboard   # or --ray auto",
        "#   python benchmarks/leaderboard.py --from-campaign runs/leaderboard",
        f'version = "{version}"',
        "controllers = [" + ", ".join(f'"{c}"' for c in CONTROLLERS) + "]",
        f"# tasks: all of the suite version's ({', '.join(suite_tasks(version))})",
        f"# suites: all of its conditions ({', '.join(suite_conditions(version))})",
    ]
    if skipped:
        lines.append("# not run: the shipped policies that do not fit the suite's task version:")
        lines += [f"#   {controller}: {reason}" for controller, reason in skipped]
    for agent in agents:
        for suite in suite_conditions(version):
            lines += ["", "[[run]]", f'controller = "{agent.controller}"', f'task = "{agent.task}"',
                      f'suite = "{suite}"']
    return "\n".join(lines) + "\n"


def run_all(jobs: list[BenchJob], runs_dir: Path, img_dir: Path, version: str, ray: str | None = None,
            ray_cpus: int | None = None, resume: bool = False) -> list[dict[str, Any]]:
    """Bench the jobs as one campaign into runs_dir (serially, or on Ray with an address); the DOC_PLOTS'
    plots are copied to img_dir. Returns the summaries with their episode rows."""
    run_campaign(jobs, runs_dir, source="benchmarks/leaderboard.py", plots=True, force=not resume, resume=resume,
                 ray_address=ray, ray_cpus=ray_cpus)
    copy_doc_plots(runs_dir, img_dir, version)
    return campaign_results(runs_dir)


def doc_plot_name(ctrl: str, task: str, suite: str, kind: str, version: str) -> str:
    """The docs/img file of a DOC_PLOTS run's plot (kind: distributions or worst_episode)."""
    if is_legacy(version):
        return legacy.doc_plot_name(ctrl, task, suite, kind)
    return page.doc_plot_name(ctrl, task, suite, kind, version)


def copy_doc_plots(runs_dir: Path, img_dir: Path, version: str = VERSION) -> None:
    """The DOC_PLOTS' distributions and worst-episode plots, from a campaign folder into img_dir."""
    for ctrl, task, suite in legacy.DOC_PLOTS if is_legacy(version) else DOC_PLOTS:
        out = runs_dir / f"{ctrl}-{task}-{suite}"
        if (out / "distributions.png").is_file():
            img_dir.mkdir(parents=True, exist_ok=True)
            for kind in ("distributions", "worst_episode"):
                if (out / f"{kind}.png").is_file():
                    shutil.copyfile(out / f"{kind}.png", img_dir / doc_plot_name(ctrl, task, suite, kind, version))


# ---- the results file: summaries with their episodes ------------------------------------------------------


def _value(column: str, text: str) -> Any:
    if column in ("success", "safe_success"):
        return text == "True"
    if column == "failure":
        return text
    if column in ("episode", "seed"):
        return int(text)
    return float(text)


def run_rows(folder: Path) -> list[dict[str, Any]]:
    """The per-episode rows (EPISODE_ROW_COLUMNS) of a bench run folder: episodes.csv, and the episode cost of
    costs.csv; [] if the folder has no episodes.csv."""
    path = Path(folder) / "episodes.csv"
    if not path.is_file():
        return []
    with open(path, newline="") as fh:
        rows = [{k: _value(k, r[k]) for k in EPISODE_ROW_COLUMNS if k in r} for r in csv.DictReader(fh)]
    costs = Path(folder) / "costs.csv"
    if costs.is_file():
        with open(costs, newline="") as fh:
            by_episode = {int(r["episode"]): float(r["episode_cost_s"]) for r in csv.DictReader(fh)}
        for r in rows:
            if r["episode"] in by_episode:
                r["episode_cost_s"] = by_episode[r["episode"]]
    return rows


def portable(value: Any) -> Any:
    """`value` (a summary) with the machine's paths in it made repository paths: a shipped policy's folder
    (a learned agent's `controller_settings.run`) as agents/pretrained/NAME, anything under the repository
    relative to it (the results file is shipped: no machine paths, tests/test_generated_docs.py)."""
    if isinstance(value, dict):
        return {k: portable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [portable(v) for v in value]
    if isinstance(value, str) and value.startswith("/"):
        shipped = "/agents/pretrained/"
        if shipped in value:
            return value[value.rindex(shipped) + 1 :]
        if value.startswith(f"{ROOT}/"):
            return value[len(str(ROOT)) + 1 :]
    return value


def campaign_results(folder: str | Path) -> list[dict[str, Any]]:
    """The summary.json of every done run of a campaign folder, in the campaign's order (`portable`), each
    with its per-episode rows (`episode_rows`)."""
    folder = Path(folder)
    out = []
    for job in read_campaign(folder)["jobs"]:
        path = folder / job["name"] / "summary.json"
        if job.get("done") and path.is_file():
            summary = portable(json.loads(path.read_text()))
            summary["episode_rows"] = run_rows(folder / job["name"])
            out.append(summary)
    return out


def read_results(path: Path) -> list[dict[str, Any]]:
    """The summaries of a results file, each with its episode rows as dicts (if the file keeps them)."""
    data = json.loads(Path(path).read_text())
    columns = data.get("episode_columns")
    summaries = data["summaries"]
    for s in summaries:
        if columns is not None and "episode_rows" in s:
            s["episode_rows"] = [dict(zip(columns, row, strict=True)) for row in s["episode_rows"]]
    return summaries


def results_text(version: str, summaries: list[dict[str, Any]]) -> str:
    """The results file: {"version", "episode_columns", "summaries"}, each summary's episode rows one line each."""
    rows: dict[str, str] = {}
    body = []
    for k, s in enumerate(summaries):
        s = dict(s)
        if "episode_rows" in s:
            token = f"@episode_rows_{k}@"
            lines = [json.dumps([r.get(c) for c in EPISODE_ROW_COLUMNS], default=str) for r in s["episode_rows"]]
            rows[f'"{token}"'] = "[\n  " + ",\n  ".join(lines) + "\n ]" if lines else "[]"
            s["episode_rows"] = token
        body.append(s)
    data: dict[str, Any] = {"version": version}
    if rows:
        data["episode_columns"] = list(EPISODE_ROW_COLUMNS)
    data["summaries"] = body
    text = json.dumps(data, indent=1, default=str)
    for token, value in rows.items():
        text = text.replace(token, value, 1)
    return text + "\n"


def write_results(path: Path, version: str, summaries: list[dict[str, Any]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as tmp:
        tmp.write_text(results_text(version, summaries))


def merge(old: list[dict[str, Any]], new: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The old summaries with the new ones' runs replaced or added (a run is its controller, task, suite)."""
    keyed = {(s["controller"], s["task"], s["suite"]): s for s in old}
    keyed.update({(s["controller"], s["task"], s["suite"]): s for s in new})
    return list(keyed.values())


def render(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str = VERSION,
           template: Path | None = None, pid_gains: str | None = None) -> str:
    """The markdown page of a suite version: its template filled with its page values (the layout of
    benchmarks/leaderboard_page.py, or for suites v1-v3 that of benchmarks/leaderboard_legacy.py)."""
    if is_legacy(version):
        return legacy.render(summaries, plots=plots, lqr=lqr, version=version,
                             template=legacy.TEMPLATE if template is None else template, pid_gains=pid_gains)
    return page.render(summaries, plots=plots, lqr=lqr, version=version, template=template, pid_gains=pid_gains)


def plot_pictures(summaries: list[dict[str, Any]], img_dir: Path, version: str) -> list[str]:
    """The page's pictures (file names in img_dir)."""
    if is_legacy(version):
        return legacy.plot_leaderboard(summaries, img_dir)
    return page.plot_safe_success(summaries, img_dir, version)


def write_page(summaries: list[dict[str, Any]], path: Path, img_dir: Path, version: str,
               lqr: str | None = None) -> list[str]:
    """Plot the pictures into img_dir, render the page and write it atomically to path; the pictures' names."""
    plots = plot_pictures(summaries, img_dir, version)
    text = render(summaries, plots=plots, lqr=lqr_report() if lqr is None else lqr, version=version)
    with atomic_file(path) as tmp:
        tmp.write_text(text)
    return plots


def default_docs(version: str) -> Path:
    """docs/benchmarks.md for the leaderboard's version, docs/benchmarks_<version>.md for another."""
    return ROOT / "docs" / ("benchmarks.md" if version == VERSION else f"benchmarks_{version}.md")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="run the benchmark leaderboard and write docs/benchmarks.md")
    ap.add_argument("--version", default=VERSION, help=f"suite version (default {VERSION})")
    ap.add_argument("--controllers", default=None, help=f"registered controllers (default: {','.join(CONTROLLERS)})")
    ap.add_argument("--agents", default=None, metavar="FOLDER",
                    help="learned agents: the policy folders of FOLDER that fit the suite's task version (default: "
                         "agents/pretrained, as ppo:pretrained/NAME); 'none' for none")
    ap.add_argument("--tasks", default=None, help="tasks (default: every task of the suite version)")
    ap.add_argument("--suites", default=None, help="conditions (default: every condition of the suite version)")
    ap.add_argument("--episodes", type=int, default=None, help="scenarios per suite (default: all)")
    ap.add_argument("--runs", default=str(ROOT / "runs" / "leaderboard"), help="folder for the full run outputs")
    ap.add_argument("--results", default=None, help="summaries JSON (default benchmarks/results/leaderboard_<v>.json)")
    ap.add_argument("--docs", default=None, help="the page (default docs/benchmarks.md; for an earlier suite version "
                                                 "docs/benchmarks_<version>.md)")
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--from-json", action="store_true", help="do not run: regenerate the page from the results JSON")
    ap.add_argument("--from-campaign", default=None, metavar="DIR",
                    help="do not run: take the summaries of a finished campaign folder (heliman bench --campaign), "
                         "store them in the results JSON and regenerate the page")
    ap.add_argument("--write-campaign", default=None, metavar="FILE",
                    help="do not run: write the leaderboard's job list as a campaign file (heliman bench --campaign)")
    ap.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                    help="run the campaign on Ray: a new local instance, or the cluster at ADDRESS (auto, HOST:6379)")
    ap.add_argument("--ray-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    ap.add_argument("--resume", action="store_true", help="finish the campaign in --runs (skips the runs done)")
    args = ap.parse_args(argv)
    version = args.version
    results = Path(args.results or ROOT / "benchmarks" / "results" / f"leaderboard_{version}.json")
    img = Path(args.img)
    docs = Path(args.docs) if args.docs else default_docs(version)
    if args.write_campaign is not None:
        if is_legacy(version):
            raise SystemExit(f"--write-campaign: the campaign of suite {version} is a fixed file "
                             "(benchmarks/campaigns/leaderboard_v2.toml)")
        with atomic_file(Path(args.write_campaign)) as tmp:
            tmp.write_text(campaign_toml(version))
        print(f"wrote {args.write_campaign}")
        return 0
    if args.from_json:
        summaries = read_results(results)
    else:
        if args.from_campaign is not None:
            new = campaign_results(args.from_campaign)
            versions = sorted({str(s.get("suite_version")) for s in new})
            if versions and versions != [str(version)]:
                raise SystemExit(f"--from-campaign {args.from_campaign}: its runs are of suite {', '.join(versions)}, "
                                 f"not {version} (give --version)")
            copy_doc_plots(Path(args.from_campaign), img, version)
        else:
            split = lambda s: [v.strip() for v in s.split(",") if v.strip()]  # noqa: E731
            controllers = split(args.controllers) if args.controllers is not None else (
                list(legacy.CONTROLLERS if is_legacy(version) else CONTROLLERS))
            agents = [] if args.agents == "none" else learned_agents(
                version, PRETRAINED if args.agents is None else Path(args.agents))
            jobs = leaderboard_jobs(controllers, split(args.tasks) if args.tasks else suite_tasks(version),
                                    split(args.suites) if args.suites else suite_conditions(version), args.episodes,
                                    version, agents)
            new = run_all(jobs, Path(args.runs), img, version, ray=args.ray, ray_cpus=args.ray_cpus,
                          resume=args.resume)
        if is_legacy(version):  # their results files keep the summaries only, as before
            new = [{k: v for k, v in s.items() if k != "episode_rows"} for s in new]
        summaries = merge(read_results(results) if results.exists() else [], new)
        write_results(results, version, summaries)
    write_page(summaries, docs, img, version)
    print(f"wrote {docs} ({len(summaries)} runs) and plots in {img}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
