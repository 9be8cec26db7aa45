"""The benchmark leaderboard: every controller on every task and suite condition, written to
docs/benchmarks.md with plots in docs/img/.

    python benchmarks/leaderboard.py                       # run everything (about 20 minutes on 2 cores)
    python benchmarks/leaderboard.py --from-json           # regenerate the page from the stored results
    python benchmarks/leaderboard.py --controllers pid --tasks traverse --suites calm --episodes 20
    python benchmarks/leaderboard.py --ray                 # the same campaign on a local Ray instance
    python benchmarks/leaderboard.py --ray auto            # ... on the Ray cluster this node belongs to
    python benchmarks/leaderboard.py --from-campaign DIR   # the page from a finished campaign folder

The leaderboard is a benchmark campaign (heliman_env/bench/campaign.py; benchmarks/campaigns/leaderboard.toml
is the same campaign as a file, for `heliman bench --campaign`): each (controller, task, condition) is one
`heliman bench` run of the suite's scenarios (100 each) on the native vector env, run serially or as Ray
tasks; its full outputs (episodes.csv, summary.json, summary.md, plots) go to
runs/leaderboard/<controller>-<task>-<condition>/ (with the campaign's campaign.json), the summaries to
benchmarks/results/leaderboard_<version>.json
(so the page can be regenerated without re-running), and the page to docs/benchmarks.md. The page's prose
is the template docs/templates/benchmarks.md; its $placeholders are the generated tables and reports and
every number the prose quotes from the results (`page_values`).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from string import Template
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from heliman_env.bench.campaign import campaign_summaries, jobs_from_product, run_campaign  # noqa: E402
from heliman_env.bench.report import fmt  # noqa: E402
from heliman_env.bench.runner import DEFAULT_BATCH  # noqa: E402
from heliman_env.bench.suite import (  # noqa: E402
    DEFAULT_VERSION,
    conditions,
    tasks,
)
from heliman_env.io import atomic_file  # noqa: E402

CONTROLLERS = ("pid", "lqr", "mpc", "operator", "zero", "random")
"""The leaderboard's controllers, in its column order (the registry has more: ppo:RUN needs a run)."""
SUITES = tuple(conditions(DEFAULT_VERSION))


def leaderboard_tasks() -> tuple[str, ...]:
    """The registered tasks that the suite version scores (the registry's, at the time of the call)."""
    return tuple(tasks(DEFAULT_VERSION))

TEMPLATE = ROOT / "docs" / "templates" / "benchmarks.md"
DEFAULT_FORCE_LIMIT_KN = 25.0  # the RSD force limit of summaries that do not record it

TARGETS = (  # (controller, task, suite, min success rate, force limit never reached)
    ("pid", "traverse", "calm", 0.95, True),
    ("pid", "straighten", "calm", 0.90, True),
)
DOC_PLOTS = (  # (controller, task, condition) whose plots run_all copies into docs/img
    ("pid", "straighten", "calm"), ("pid", "straighten", "sea_state"), ("pid", "traverse", "calm"),
    ("pid", "traverse", "sea_state"), ("pid", "stow", "calm"), ("lqr", "straighten", "calm"),
    ("operator", "straighten", "calm"), ("operator", "traverse", "sea_state"), ("mpc", "traverse", "windy"),
    ("mpc", "straighten", "sea_state"),
)  # fmt: skip
NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven",
                "twelve")


def leaderboard_jobs(controllers: list[str], tasks: list[str], suites: list[str], episodes: int | None,
                     version: str) -> list[Any]:
    """The campaign's runs: every (task, controller, suite), in the page's order."""
    return [job for task in tasks for job in jobs_from_product(controllers, [task], suites, episodes=episodes,
                                                               version=version)]


def run_all(controllers: list[str], tasks: list[str], suites: list[str], episodes: int | None, version: str,
            runs_dir: Path, img_dir: Path, ray: str | None = None, ray_cpus: int | None = None,
            resume: bool = False) -> list[dict[str, Any]]:
    """Bench every (task, controller, suite) as one campaign into runs_dir (serially, or on Ray with an
    address); the DOC_PLOTS' plots are copied to img_dir."""
    jobs = leaderboard_jobs(controllers, tasks, suites, episodes, version)
    summaries = run_campaign(jobs, runs_dir, source="benchmarks/leaderboard.py", plots=True, force=not resume,
                             resume=resume, ray_address=ray, ray_cpus=ray_cpus)
    copy_doc_plots(runs_dir, img_dir)
    return summaries


def copy_doc_plots(runs_dir: Path, img_dir: Path) -> None:
    """The DOC_PLOTS' distributions and worst-episode plots, from a campaign folder into img_dir."""
    for ctrl, task, suite in DOC_PLOTS:
        out = runs_dir / f"{ctrl}-{task}-{suite}"
        if (out / "distributions.png").is_file():
            img_dir.mkdir(parents=True, exist_ok=True)
            for name in ("distributions", "worst_episode"):
                if (out / f"{name}.png").is_file():
                    shutil.copyfile(out / f"{name}.png", img_dir / f"bench_{ctrl}_{task}_{suite}_{name}.png")


def plot_leaderboard(summaries: list[dict[str, Any]], img_dir: Path) -> list[str]:
    """One bar chart per task (success, time, peak force by controller and condition); the file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = []
    tasks = [t for t in leaderboard_tasks() if any(s["task"] == t for s in summaries)]
    for task in tasks:
        rows = [s for s in summaries if s["task"] == task]
        ctrls = [c for c in CONTROLLERS if any(s["controller"] == c for s in rows)]
        ctrls += sorted({s["controller"] for s in rows} - set(ctrls))
        suites = [c for c in SUITES if any(s["suite"] == c for s in rows)]
        fig, axes = plt.subplots(1, 3, figsize=(14, 4), constrained_layout=True)
        width = 0.8 / max(len(suites), 1)
        x = np.arange(len(ctrls))
        for k, suite in enumerate(suites):
            get = {s["controller"]: s for s in rows if s["suite"] == suite}
            sr = [100 * get[c]["success_rate"] if c in get else np.nan for c in ctrls]
            tm = [get[c]["mean_time_s"] if c in get and get[c]["mean_time_s"] is not None else np.nan for c in ctrls]
            pf = [get[c]["peak_probe_force_kN"] if c in get else np.nan for c in ctrls]
            for ax, vals in zip(axes, (sr, tm, pf)):
                ax.bar(x + (k - (len(suites) - 1) / 2) * width, vals, width, label=suite)
        axes[0].set(ylabel="success rate (%)", ylim=(0, 105))
        axes[1].set(ylabel="mean time to complete (s)")
        axes[2].set(ylabel="peak probe force (kN)")
        axes[2].axhline(rows[0].get("rsd_force_limit_kN", 25.0), color="C3", ls="--", lw=1)
        for ax in axes:
            ax.set_xticks(x, ctrls)
            ax.grid(True, axis="y", alpha=0.3)
        axes[0].legend()
        fig.suptitle(f"{task}: controllers x suite conditions ({rows[0]['episodes']} scenarios each)")
        name = f"leaderboard_{task}.png"
        img_dir.mkdir(parents=True, exist_ok=True)
        with atomic_file(img_dir / name) as tmp:
            fig.savefig(tmp, format="png", dpi=80)
        plt.close(fig)
        names.append(name)
    return names


def table(summaries: list[dict[str, Any]], task: str) -> str:
    """The markdown leaderboard of one task: one row per (controller, condition)."""
    rows = [s for s in summaries if s["task"] == task]
    order = {c: k for k, c in enumerate(CONTROLLERS)}
    rows.sort(key=lambda s: (order.get(s["controller"], 99), SUITES.index(s["suite"]) if s["suite"] in SUITES else 9))
    head = ("| controller | suite | success | mean time (s) | p95 time (s) | peak probe force kN (% limit) | "
            "episodes at force limit | peak side-force ratio | sliding (s) | travel hits | lock exceed. | "
            "min clearance (m) | effort (s) | cost | failures |")
    lines = [head, "|" + "---|" * 15]
    for s in rows:
        fails = ", ".join(f"{k} {v}" for k, v in sorted((s.get("failures") or {}).items())) or "-"
        lines.append(
            f"| {s['controller']} | {s['suite']} | {fmt(s['success_rate'], '{:.0%}')} | "
            f"{fmt(s['mean_time_s'], '{:.1f}')} | "
            f"{fmt(s['p95_time_s'], '{:.1f}')} | {s['peak_probe_force_kN']:.1f} ({s['peak_probe_force_pct']:.0f} %) | "
            f"{s['force_limit_episodes']} | {s['peak_side_force_ratio']:.2f} | {s['mean_sliding_time_s']:.2f} | "
            f"{s['travel_limit_hits']} | {s['lock_side_load_exceedances']} | {s['min_clearance_m']:.2f} | "
            f"{s['mean_control_effort']:.1f} | {s['cost']:.1f} | {fails} |")
    return "\n".join(lines)


def lqr_report() -> str:
    """The LQR baseline's poles and margins table (a note if python-control is missing)."""
    try:
        from baselines.lqr import load_lqr_settings, report
    except ImportError as exc:  # python-control missing
        return f"(python-control not available: {exc})"
    return report(load_lqr_settings(None))


# ---- the generated parts of the page -------------------------------------------------------------------


def find_summary(summaries: list[dict[str, Any]], ctrl: str, task: str, suite: str) -> dict[str, Any] | None:
    """The summary of one (controller, task, suite) run, or None if it was not run."""
    for s in summaries:
        if (s["controller"], s["task"], s["suite"]) == (ctrl, task, suite):
            return s
    return None


def targets_table(summaries: list[dict[str, Any]]) -> str:
    """Markdown table of the TARGETS against the measured summaries."""
    lines = ["| target | measured | met |", "|---|---|---|"]
    for ctrl, task, suite, rate, no_limit in TARGETS:
        s = find_summary(summaries, ctrl, task, suite)
        if s is None:
            lines.append(f"| {ctrl} {task} {suite}: success >= {rate:.0%} | not run | - |")
            continue
        ok = s["success_rate"] >= rate
        lines.append(f"| {ctrl} on {task} / {suite}: success >= {rate:.0%} | {s['success_rate']:.0%} | "
                     f"{'yes' if ok else 'no'} |")
        if no_limit:
            limit = s.get("rsd_force_limit_kN", DEFAULT_FORCE_LIMIT_KN)
            never = s["force_limit_episodes"] == 0 and s["peak_probe_force_kN"] < limit
            lines.append(f"| {ctrl} on {task} / {suite}: probe force never at the RSD limit | peak "
                         f"{s['peak_probe_force_kN']:.1f} kN ({s['peak_probe_force_pct']:.0f} %), "
                         f"{s['force_limit_episodes']} episodes at the limit | {'yes' if never else 'no'} |")
    return "\n".join(lines)


def plots_table() -> str:
    """Markdown table of the DOC_PLOTS images (paths relative to docs/)."""
    lines = ["| run | distributions | worst episode |", "|---|---|---|"]
    for ctrl, task, cond in DOC_PLOTS:
        stem = f"img/bench_{ctrl}_{task}_{cond}"
        lines.append(f"| {ctrl}, {task}, {cond.replace('_', ' ')} | ![]({stem}_distributions.png) | "
                     f"![]({stem}_worst_episode.png) |")
    return "\n".join(lines)


def overview_table(summaries: list[dict[str, Any]]) -> str:
    """Markdown table per controller over all its runs: worst success rate, largest peak force, limit hits."""
    lines = ["| controller | runs | lowest success rate | largest peak probe force | episodes at the force limit |",
             "|---|---|---|---|---|"]
    seen: list[str] = []
    for s in summaries:
        if s["controller"] not in seen:
            seen.append(s["controller"])
    for ctrl in seen:
        rows = [s for s in summaries if s["controller"] == ctrl]
        worst = min(rows, key=lambda s: s["success_rate"])
        peak = max(rows, key=lambda s: s["peak_probe_force_kN"])
        at_limit = sum(s["force_limit_episodes"] for s in rows)
        n = sum(s["episodes"] for s in rows)
        lines.append(f"| {ctrl} | {len(rows)} | {worst['success_rate']:.0%} ({worst['task']} / {worst['suite']}) | "
                     f"{peak['peak_probe_force_kN']:.1f} kN, {peak['peak_probe_force_pct']:.0f} % ({peak['task']} / "
                     f"{peak['suite']}) | {at_limit} of {n} |")
    return "\n".join(lines)


def pid_gains_text() -> str:
    """The PID baseline's configuration file, as shown on the page."""
    return (ROOT / "baselines" / "configs" / "pid.toml").read_text().strip()


def leaderboard_tables(summaries: list[dict[str, Any]], plots: list[str]) -> str:
    """One section per task that was run: its table and, if plotted, its leaderboard figure."""
    sections = []
    for task in leaderboard_tasks():
        if not any(s["task"] == task for s in summaries):
            continue
        section = f"### {task}\n\n{table(summaries, task)}"
        name = f"leaderboard_{task}.png"
        if name in plots:
            section += f"\n\n![{task} leaderboard](img/{name})"
        sections.append(section)
    return "\n\n".join(sections)


# ---- numbers the prose quotes, computed from the summaries ---------------------------------------------


def _span(values: Iterable[float], spec: str = "{:g}") -> str:
    """'a' if every value formats the same, else 'lo-hi'; 'n/a' for none."""
    vals = list(values)
    if not vals:
        return "n/a"
    lo, hi = spec.format(min(vals)), spec.format(max(vals))
    return lo if lo == hi else f"{lo}-{hi}"


def _peak_pct(summaries: list[dict[str, Any]], ctrl: str, suite: str) -> str:
    """Largest peak probe force (% of the RSD limit) of a controller's runs under one condition."""
    pcts = [s["peak_probe_force_pct"] for s in summaries if (s["controller"], s["suite"]) == (ctrl, suite)]
    return f"{max(pcts):.0f}" if pcts else "n/a"


def page_values(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str) -> dict[str, str]:
    """Every placeholder of the template: generated tables and reports, and the quoted results."""
    episodes = [s["episodes"] for s in summaries]
    walls = [s["wall_time_s"] for s in summaries if s.get("wall_time_s") is not None]
    lqr_calm = find_summary(summaries, "lqr", "straighten", "calm")
    op_calm = find_summary(summaries, "operator", "straighten", "calm")
    n_suites = len({(s["task"], s["suite"]) for s in summaries})
    return {
        "version": version,
        "targets_table": targets_table(summaries),
        "leaderboard_tables": leaderboard_tables(summaries, plots),
        "plots_table": plots_table(),
        "pid_gains": pid_gains_text(),
        "lqr_report": lqr,
        "overview_table": overview_table(summaries),
        "episodes": _span(episodes),
        "batch": _span(min(DEFAULT_BATCH, n) for n in episodes),
        "force_limit_kN": _span(s.get("rsd_force_limit_kN", DEFAULT_FORCE_LIMIT_KN) for s in summaries),
        "suites_per_controller": NUMBER_WORDS[n_suites] if n_suites < len(NUMBER_WORDS) else str(n_suites),
        "pid_seaway_pct": _peak_pct(summaries, "pid", "sea_state"),
        "lqr_seaway_pct": _peak_pct(summaries, "lqr", "sea_state"),
        "pid_calm_pct": _peak_pct(summaries, "pid", "calm"),
        "lqr_calm_pct": _peak_pct(summaries, "lqr", "calm"),
        "lqr_straighten_calm_success": f"{100 * lqr_calm['success_rate']:.0f}" if lqr_calm else "n/a",
        "operator_straighten_calm_at_limit": str(op_calm["force_limit_episodes"]) if op_calm else "n/a",
        "wall_range": _span(walls, "{:.0f}"),
        "wall_total_min": f"{sum(walls) / 60:.0f}" if walls else "n/a",
    }  # fmt: skip


# ---- the template ---------------------------------------------------------------------------------------


class TemplateError(ValueError):
    """The page template and the values do not fit (a placeholder without a value, or a bad `$`)."""


def placeholders(text: str) -> set[str]:
    """The names of the `$name` / `${name}` placeholders of a string.Template text."""
    return {m["named"] or m["braced"] for m in Template.pattern.finditer(text) if m["named"] or m["braced"]}


def fill_template(text: str, values: Mapping[str, str], source: str = "template") -> str:
    """Substitute every placeholder of `text`; a placeholder without a value raises TemplateError."""
    missing = sorted(placeholders(text) - set(values))
    if missing:
        raise TemplateError(f"{source}: no value for placeholder(s) {', '.join('$' + n for n in missing)}")
    try:
        return Template(text).substitute(values)
    except ValueError as exc:  # a `$` that is not a placeholder (write `$$` for a dollar sign)
        raise TemplateError(f"{source}: {exc}") from exc


def read_template(path: Path = TEMPLATE) -> str:
    """The template's text without its leading `<!-- ... -->` note to editors."""
    text = path.read_text()
    if text.startswith("<!--"):
        text = text[text.index("-->") + 3 :].lstrip("\n")
    return text


def render(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str,
           template: Path = TEMPLATE) -> str:
    """The markdown page: the template filled with `page_values`."""
    values = page_values(summaries, plots=plots, lqr=lqr, version=version)
    return fill_template(read_template(template), values, source=str(template)).rstrip() + "\n"


def write_page(summaries: list[dict[str, Any]], path: Path, plots: list[str], lqr: str, version: str) -> None:
    """Render the page and write it atomically to path."""
    text = render(summaries, plots=plots, lqr=lqr, version=version)
    with atomic_file(path) as tmp:
        tmp.write_text(text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="run the benchmark leaderboard and write docs/benchmarks.md")
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--tasks", default=",".join(leaderboard_tasks()))
    ap.add_argument("--suites", default=",".join(SUITES))
    ap.add_argument("--episodes", type=int, default=None, help="scenarios per suite (default: all)")
    ap.add_argument("--version", default=DEFAULT_VERSION, help="suite version")
    ap.add_argument("--runs", default=str(ROOT / "runs" / "leaderboard"), help="folder for the full run outputs")
    ap.add_argument("--results", default=None, help="summaries JSON (default benchmarks/results/leaderboard_<v>.json)")
    ap.add_argument("--docs", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--from-json", action="store_true", help="do not run: regenerate the page from the results JSON")
    ap.add_argument("--from-campaign", default=None, metavar="DIR",
                    help="do not run: take the summaries of a finished campaign folder (heliman bench --campaign), "
                         "store them in the results JSON and regenerate the page")
    ap.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                    help="run the campaign on Ray: a new local instance, or the cluster at ADDRESS (auto, HOST:6379)")
    ap.add_argument("--ray-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    ap.add_argument("--resume", action="store_true", help="finish the campaign in --runs (skips the runs done)")
    args = ap.parse_args(argv)
    results = Path(args.results or ROOT / "benchmarks" / "results" / f"leaderboard_{args.version}.json")
    img = Path(args.img)
    if args.from_json:
        summaries = json.loads(results.read_text())["summaries"]
    else:
        if args.from_campaign is not None:
            new = campaign_summaries(args.from_campaign)
            copy_doc_plots(Path(args.from_campaign), img)
        else:
            split = lambda s: [v.strip() for v in s.split(",") if v.strip()]  # noqa: E731
            new = run_all(split(args.controllers), split(args.tasks), split(args.suites), args.episodes,
                          args.version, Path(args.runs), img, ray=args.ray, ray_cpus=args.ray_cpus,
                          resume=args.resume)
        old = json.loads(results.read_text())["summaries"] if results.exists() else []
        keyed = {(s["controller"], s["task"], s["suite"]): s for s in old}
        keyed.update({(s["controller"], s["task"], s["suite"]): s for s in new})
        summaries = list(keyed.values())
        results.parent.mkdir(parents=True, exist_ok=True)
        with atomic_file(results) as tmp:
            tmp.write_text(json.dumps({"version": args.version, "summaries": summaries}, indent=1, default=str) + "\n")
    plots = plot_leaderboard(summaries, img)
    write_page(summaries, Path(args.docs), plots, lqr_report(), args.version)
    print(f"wrote {args.docs} ({len(summaries)} runs) and plots in {img}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
