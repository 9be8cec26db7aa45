"""The leaderboard pages of the suite versions v1-v3 (the v0 and v1 tasks), as benchmarks/leaderboard.py
rendered them before suite v4: one wide table per task and a bar chart per task, the text of
docs/templates/benchmarks.md. Kept so that the published pages regenerate from their results files
(benchmarks/results/leaderboard_v1.json ... _v3.json) exactly as they were published
(tests/benchmarks/test_leaderboard.py compares them with tests/benchmarks/golden/). Do not change the output
of this module; a new page layout belongs to a new suite version (benchmarks/leaderboard.py).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from benchmarks.leaderboard_template import (
    TEMPLATES,
    fill_template,
    lqr_report,
    number_word,
    pid_gains_text,
    read_template,
)
from benchmarks.leaderboard_template import span as _span
from heliman_env.bench.report import fmt
from heliman_env.bench.runner import DEFAULT_BATCH
from heliman_env.bench.suite import conditions, tasks
from heliman_env.io import atomic_file

VERSIONS = ("v1", "v2", "v3")
"""The suite versions whose page this module renders."""
TEMPLATE = TEMPLATES / "benchmarks.md"
CONTROLLERS = ("pid", "lqr", "mpc", "operator", "zero", "random")
"""The controllers of these pages, in their column order."""
SUITES = tuple(conditions("v2"))
"""The row order of the conditions (the v2 suite's; the pages of v1 and v3 were rendered with it)."""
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


def leaderboard_tasks() -> tuple[str, ...]:
    """The tasks of these pages (the v2 suite's task names, in the registry's order)."""
    return tuple(tasks("v2"))


def doc_plot_name(ctrl: str, task: str, suite: str, kind: str) -> str:
    """The docs/img file of a DOC_PLOTS run's plot (kind: distributions or worst_episode)."""
    return f"bench_{ctrl}_{task}_{suite}_{kind}.png"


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


def _peak_pct(summaries: list[dict[str, Any]], ctrl: str, suite: str) -> str:
    """Largest peak probe force (% of the RSD limit) of a controller's runs under one condition."""
    pcts = [s["peak_probe_force_pct"] for s in summaries if (s["controller"], s["suite"]) == (ctrl, suite)]
    return f"{max(pcts):.0f}" if pcts else "n/a"


def page_values(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str,
                pid_gains: str | None = None) -> dict[str, str]:
    """Every placeholder of the template: generated tables and reports, and the quoted results (pid_gains:
    the PID configuration shown, default baselines/configs/pid.toml as it is)."""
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
        "pid_gains": pid_gains_text() if pid_gains is None else pid_gains,
        "lqr_report": lqr,
        "overview_table": overview_table(summaries),
        "episodes": _span(episodes),
        "batch": _span(min(DEFAULT_BATCH, n) for n in episodes),
        "force_limit_kN": _span(s.get("rsd_force_limit_kN", DEFAULT_FORCE_LIMIT_KN) for s in summaries),
        "suites_per_controller": number_word(n_suites),
        "pid_seaway_pct": _peak_pct(summaries, "pid", "sea_state"),
        "lqr_seaway_pct": _peak_pct(summaries, "lqr", "sea_state"),
        "pid_calm_pct": _peak_pct(summaries, "pid", "calm"),
        "lqr_calm_pct": _peak_pct(summaries, "lqr", "calm"),
        "lqr_straighten_calm_success": f"{100 * lqr_calm['success_rate']:.0f}" if lqr_calm else "n/a",
        "operator_straighten_calm_at_limit": str(op_calm["force_limit_episodes"]) if op_calm else "n/a",
        "wall_range": _span(walls, "{:.0f}"),
        "wall_total_min": f"{sum(walls) / 60:.0f}" if walls else "n/a",
    }  # fmt: skip


def render(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str,
           template: Path = TEMPLATE, pid_gains: str | None = None) -> str:
    """The markdown page: the template filled with `page_values`."""
    values = page_values(summaries, plots=plots, lqr=lqr, version=version, pid_gains=pid_gains)
    return fill_template(read_template(template), values, source=str(template)).rstrip() + "\n"


def write_page(summaries: list[dict[str, Any]], path: Path, img_dir: Path, version: str,
               lqr: str | None = None) -> None:
    """The bar charts into img_dir and the page, written atomically to path."""
    plots = plot_leaderboard(summaries, img_dir)
    text = render(summaries, plots=plots, lqr=lqr_report() if lqr is None else lqr, version=version)
    with atomic_file(path) as tmp:
        tmp.write_text(text)
