"""The leaderboard page of suite v4 and later (docs/benchmarks.md from docs/templates/benchmarks_v4.md):
the ranking by safe success, one table per task of every controller x condition, the floor statistics
computed from the results file's episode rows, one picture per task of safe success against the mean
per-episode peak probe force, and every value of the template (`page_values`). benchmarks/leaderboard.py
runs the campaign, keeps the results and calls this module; the pages of suites v1-v3 are
benchmarks/leaderboard_legacy.py's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from benchmarks.leaderboard_template import (
    TEMPLATES,
    fill_template,
    number_word,
    pid_gains_text,
    read_template,
    span,
)
from heliman_env.bench.report import fmt
from heliman_env.bench.runner import DEFAULT_BATCH
from heliman_env.bench.suite import conditions, load_suite, read_suite_file, tasks
from heliman_env.envs.registry import get_task
from heliman_env.io import atomic_file

VERSION = "v4"
"""The suite version of the leaderboard (docs/benchmarks.md); benchmarks/leaderboard.py --version renders another."""
CONTROLLERS = ("pid", "lqr", "mpc", "operator", "zero", "random")
"""The registered controllers of the leaderboard, run on every task, in its order (the learned agents follow)."""
TEMPLATE = TEMPLATES / "benchmarks_v4.md"
"""The text of the page (the earlier versions': leaderboard_legacy.TEMPLATE)."""
DOC_PLOTS = (  # (controller, task, condition) whose bench plots are copied into docs/img and shown
    ("pid", "straighten", "calm"), ("pid", "straighten", "sea_state"), ("pid", "traverse", "sea_state"),
    ("pid", "stow", "degraded"), ("lqr", "straighten", "windy"), ("mpc", "traverse", "sea_state"),
    ("mpc", "stow", "sea_state"), ("operator", "straighten", "calm"), ("operator", "traverse", "delayed"),
)  # fmt: skip
STYLE = (("C0", "o"), ("C1", "s"), ("C2", "D"), ("C3", "^"), ("C7", "v"), ("C5", "X"), ("C4", "P"), ("C6", "*"),
         ("C8", "h"), ("C9", "p"), ("k", "<"), ("C1", ">"), ("C0", "d"))
"""(colour, marker) of the picture's controllers, in the page's controller order."""


def suite_tasks(version: str = VERSION) -> tuple[str, ...]:
    """The registered tasks that the suite version scores (the registry's, at the time of the call)."""
    return tuple(tasks(version))


def suite_conditions(version: str = VERSION) -> tuple[str, ...]:
    """The conditions of the suite version, in its file's order."""
    return tuple(conditions(version))


def doc_plot_name(ctrl: str, task: str, suite: str, kind: str, version: str = VERSION) -> str:
    """The docs/img file of a DOC_PLOTS run's plot (kind: distributions or worst_episode)."""
    return f"bench_{version}_{ctrl}_{task}_{suite}_{kind}.png"


# ---- the page of suite v4: tables ---------------------------------------------------------------------------


def controller_order(summaries: list[dict[str, Any]]) -> list[str]:
    """The controllers of the summaries: CONTROLLERS first, then the others (learned agents) by name."""
    present = {s["controller"] for s in summaries}
    return [c for c in CONTROLLERS if c in present] + sorted(present - set(CONTROLLERS))


def condition_order(summaries: list[dict[str, Any]], version: str) -> list[str]:
    """The conditions of the summaries in the suite file's order (unknown ones after, by name)."""
    present = {s["suite"] for s in summaries}
    known = [c for c in suite_conditions(version) if c in present]
    return known + sorted(present - set(known))


def rank_key(s: dict[str, Any], order: Sequence[str] = ()) -> tuple:
    """The leaderboard's ranking: the safe-success rate (higher first), then the mean per-episode peak probe
    force (lower first), then the page's controller order."""
    pos = list(order).index(s["controller"]) if s["controller"] in order else len(order)
    return (-s["safe_success_rate"], s["mean_peak_probe_force_kN"], pos, s["controller"])


def ranked(summaries: list[dict[str, Any]], task: str, version: str) -> list[tuple[str, list[dict[str, Any]]]]:
    """Per condition (suite order) the task's runs in the ranking's order."""
    rows = [s for s in summaries if s["task"] == task]
    order = controller_order(rows)
    return [(c, sorted((s for s in rows if s["suite"] == c), key=lambda s: rank_key(s, order)))
            for c in condition_order(rows, version)]


def signed(value: float | None) -> str:
    """'+1.2' / '-0.3' (kN, one decimal; a value that rounds to zero is '+0.0'), '-' for none."""
    if value is None or not math.isfinite(value):
        return "-"
    rounded = round(float(value), 1)
    return f"{rounded if rounded != 0 else 0.0:+.1f}"


def failures_text(s: dict[str, Any]) -> str:
    return ", ".join(f"{k} {v}" for k, v in sorted((s.get("failures") or {}).items())) or "-"


def table(summaries: list[dict[str, Any]], task: str, version: str = VERSION) -> str:
    """The markdown leaderboard of one task: one row per (condition, controller), ranked within a condition."""
    lines = ["| condition | rank | controller | safe success | success | peak (kN) | mean peak (kN) | "
             "mean excess (kN) | largest excess (kN) | mean time (s) | failures |", "|" + "---|" * 11]
    for cond, runs in ranked(summaries, task, version):
        for k, s in enumerate(runs):
            lines.append(
                f"| {cond} | {k + 1} | {s['controller']} | {fmt(s['safe_success_rate'], '{:.0%}')} | "
                f"{fmt(s['success_rate'], '{:.0%}')} | {fmt(s['peak_probe_force_kN'], '{:.1f}')} | "
                f"{fmt(s['mean_peak_probe_force_kN'], '{:.1f}')} | {signed(s.get('mean_excess_kN'))} | "
                f"{signed(s.get('max_excess_kN'))} | {fmt(s['mean_time_s'], '{:.1f}')} | {failures_text(s)} |")
    return "\n".join(lines)


def picture_name(task: str, version: str) -> str:
    return f"leaderboard_{task}_{version}.png"


def leaderboard_tables(summaries: list[dict[str, Any]], plots: list[str], version: str) -> str:
    """One section per task that was run: its table and, if plotted, its picture."""
    sections = []
    for task in task_order(summaries, version):
        section = f"### {task}\n\n{table(summaries, task, version)}"
        name = picture_name(task, version)
        if name in plots:
            section += (f"\n\n![{task}: safe success against the mean per-episode peak probe force, per controller "
                        f"and condition](img/{name})")
        sections.append(section)
    return "\n\n".join(sections)


def task_order(summaries: list[dict[str, Any]], version: str) -> list[str]:
    present = {s["task"] for s in summaries}
    return [t for t in suite_tasks(version) if t in present] + sorted(present - set(suite_tasks(version)))


def ranking_table(summaries: list[dict[str, Any]], version: str, places: int = 3) -> str:
    """Per (task, condition) the first `places` controllers of the ranking: safe success and mean peak."""
    lines = ["| task | condition | " + " | ".join(("first", "second", "third", "fourth")[:places]) + " |",
             "|---|---|" + "---|" * places]
    for task in task_order(summaries, version):
        for cond, runs in ranked(summaries, task, version):
            cells = [f"{s['controller']} ({s['safe_success_rate']:.0%}, {s['mean_peak_probe_force_kN']:.1f} kN)"
                     for s in runs[:places]]
            lines.append(f"| {task} | {cond} | " + " | ".join(cells + ["-"] * (places - len(cells))) + " |")
    return "\n".join(lines)


def _rows(s: dict[str, Any]) -> list[dict[str, Any]]:
    return s.get("episode_rows") or []


def overview_table(summaries: list[dict[str, Any]], version: str) -> str:
    """Per controller over all its runs: the lowest safe-success rate, the largest peak, and why successful
    episodes were not safe ones (over the force budget, over the cost budget), from the episode rows."""
    lines = ["| controller | runs | episodes | lowest safe success | largest peak probe force | successes over the "
             "force budget | successes over the cost budget |", "|---|---|---|---|---|---|---|"]
    for ctrl in controller_order(summaries):
        runs = [s for s in summaries if s["controller"] == ctrl]
        worst = min(runs, key=lambda s: s["safe_success_rate"])
        peak = max(runs, key=lambda s: s["peak_probe_force_kN"])
        n = sum(s["episodes"] for s in runs)
        over_force = over_cost = 0
        have_rows = all(len(_rows(s)) == s["episodes"] for s in runs)
        for s in runs:
            budget = s.get("force_budget_kN")
            cost_budget = s.get("cost_budget_s")
            for r in _rows(s):
                if r["success"] and budget is not None and r["peak_probe_force_kN"] > budget * (1 + 1e-6):
                    over_force += 1
                if (r["success"] and cost_budget is not None and r.get("episode_cost_s") is not None
                        and r["episode_cost_s"] > cost_budget + 1e-9):
                    over_cost += 1
        lines.append(f"| {ctrl} | {len(runs)} | {n} | {worst['safe_success_rate']:.0%} ({worst['task']} / "
                     f"{worst['suite']}) | {peak['peak_probe_force_kN']:.1f} kN ({peak['task']} / {peak['suite']}) | "
                     f"{over_force if have_rows else 'n/a'} | {over_cost if have_rows else 'n/a'} |")
    return "\n".join(lines)


# ---- the page of suite v4: the floor statistics -------------------------------------------------------------


def floor_cells(summaries: list[dict[str, Any]], version: str) -> list[dict[str, Any]]:
    """Per (task, condition) of the results the scenarios' floors (one per seed: the floor is the scenario's,
    whatever the controller) against the force budget, from the episode rows."""
    out = []
    for task in task_order(summaries, version):
        runs = [s for s in summaries if s["task"] == task]
        for cond in condition_order(runs, version):
            cell = [s for s in runs if s["suite"] == cond]
            floors: dict[int, float] = {}
            for s in cell:
                for r in _rows(s):
                    floors.setdefault(r["seed"], r["floor_kN"])
            if not floors:
                continue
            budget = next(s["force_budget_kN"] for s in cell if s.get("force_budget_kN") is not None)
            values = sorted(floors.values())
            under = sum(v <= budget * (1 + 1e-9) for v in values)
            out.append({"task": task, "suite": cond, "scenarios": len(values), "under": under,
                        "share": under / len(values), "median_kN": values[len(values) // 2] if len(values) % 2
                        else 0.5 * (values[len(values) // 2 - 1] + values[len(values) // 2]),
                        "max_kN": values[-1], "budget_kN": budget})
    return out


def floor_table(cells: list[dict[str, Any]]) -> str:
    lines = ["| task | condition | scenarios | floor at or under the budget | median floor (kN) | largest floor (kN) |",
             "|---|---|---|---|---|---|"]
    for c in cells:
        lines.append(f"| {c['task']} | {c['suite']} | {c['scenarios']} | {c['under']} ({c['share']:.0%}) | "
                     f"{c['median_kN']:.1f} | {c['max_kN']:.1f} |")
    return "\n".join(lines) if cells else "(the results file keeps no episode rows: no floor statistics)"


# ---- the page of suite v4: the picture ----------------------------------------------------------------------


def controller_styles(summaries: list[dict[str, Any]]) -> dict[str, tuple[str, str]]:
    """(colour, marker) per controller: CONTROLLERS' fixed, the learned agents' the next ones in name order."""
    learned = [c for c in controller_order(summaries) if c not in CONTROLLERS]
    out = {c: STYLE[k] for k, c in enumerate(CONTROLLERS)}
    out.update({c: STYLE[(len(CONTROLLERS) + k) % len(STYLE)] for k, c in enumerate(learned)})
    return out


def plot_safe_success(summaries: list[dict[str, Any]], img_dir: Path, version: str = VERSION) -> list[str]:
    """One picture per task: the safe-success rate against the mean per-episode peak probe force of every
    controller (colour and marker), one panel per condition, the force budget and the RSD limit marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    names = []
    for task in task_order(summaries, version):
        rows = [s for s in summaries if s["task"] == task]
        ctrls = controller_order(rows)
        style = controller_styles(summaries)
        conds = condition_order(rows, version)
        ncols = min(3, len(conds))
        nrows = math.ceil(len(conds) / ncols)
        fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols + 2.8, 3.1 * nrows + 0.7), sharex=True,
                                 sharey=True, squeeze=False, layout="constrained")
        budget = next((s["force_budget_kN"] for s in rows if s.get("force_budget_kN") is not None), None)
        limit = max(s.get("rsd_force_limit_kN", 25.0) for s in rows)
        xmax = 1.05 * max([limit] + [s["mean_peak_probe_force_kN"] for s in rows])
        for ax, cond in zip(axes.flat, conds, strict=False):
            if budget is not None:
                ax.axvspan(0.0, budget, color="0.94", zorder=0)
                ax.axvline(budget, color="C3", ls="--", lw=1.2, zorder=1)
            ax.axvline(limit, color="0.35", ls=":", lw=1.2, zorder=1)
            for s in (s for s in rows if s["suite"] == cond):
                colour, marker = style[s["controller"]]
                ax.scatter(s["mean_peak_probe_force_kN"], 100.0 * s["safe_success_rate"], s=70, color=colour,
                           marker=marker, edgecolor="k", linewidths=0.6, alpha=0.9, zorder=3)
            ax.set_title(cond.replace("_", " "), fontsize=10)
            ax.set(xlim=(-0.02 * xmax, xmax), ylim=(-5.0, 105.0))
            ax.grid(True, alpha=0.3)
        for ax in axes.flat[len(conds):]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("mean per-episode peak probe force (kN)")
        for ax in axes[:, 0]:
            ax.set_ylabel("safe success (%)")
        handles = [Line2D([], [], ls="", marker=style[c][1], color=style[c][0], markeredgecolor="k", markersize=8,
                          label=c) for c in ctrls]
        if budget is not None:
            pct = 100.0 * budget / limit
            handles.append(Line2D([], [], color="C3", ls="--", label=f"force budget {budget:g} kN ({pct:.0f} %)"))
        handles.append(Line2D([], [], color="0.35", ls=":", label=f"RSD force limit {limit:g} kN"))
        fig.legend(handles=handles, loc="outside right center", fontsize=9, title="controller", frameon=False)
        episodes = span(s["episodes"] for s in rows)
        fig.suptitle(f"{task} (suite {version}): safe success against the mean per-episode peak probe force "
                     f"({episodes} scenarios per point)", fontsize=11)
        name = picture_name(task, version)
        img_dir.mkdir(parents=True, exist_ok=True)
        with atomic_file(img_dir / name) as tmp:
            fig.savefig(tmp, format="png", dpi=90)
        plt.close(fig)
        names.append(name)
    return names


# ---- the page of suite v4: every value of the template ------------------------------------------------------


def find_summary(summaries: list[dict[str, Any]], ctrl: str, task: str, suite: str) -> dict[str, Any] | None:
    """The summary of one (controller, task, suite) run, or None if it was not run."""
    for s in summaries:
        if (s["controller"], s["task"], s["suite"]) == (ctrl, task, suite):
            return s
    return None


def conditions_list(version: str) -> str:
    """The suite's conditions with their descriptions from the conditions file (heliman_env/data/conditions.toml)."""
    first = suite_tasks(version)[0]
    lines = []
    for cond in suite_conditions(version):
        suite = load_suite(first, cond, version)
        named = f" (the conditions file's `{suite.disturbance}`)" if suite.disturbance != cond else ""
        lines.append(f"- {cond}{named}: {suite.description};")
    if lines:
        lines[-1] = lines[-1][:-1] + "."
    return "\n".join(lines)


def cost_budgets_text(version: str) -> str:
    """The tasks' cost budgets, e.g. '1 s (straighten, traverse), 2 s (stow)', from the registry."""
    by_budget: dict[float, list[str]] = {}
    for task in suite_tasks(version):
        spec = get_task(load_suite(task, suite_conditions(version)[0], version).env_id)
        by_budget.setdefault(float(spec.cost_budget), []).append(task)
    return ", ".join(f"{b:g} s ({', '.join(t)})" for b, t in sorted(by_budget.items()))


def cost_terms_text(version: str) -> str:
    """The cost terms of the suite's tasks with their meaning (the first task's; the others' where they differ)."""
    texts: dict[str, list[str]] = {}
    for task in suite_tasks(version):
        spec = get_task(load_suite(task, suite_conditions(version)[0], version).env_id)
        text = "; ".join(f"`{c.name}` ({c.meaning})" for c in spec.costs)
        texts.setdefault(text, []).append(task)
    if len(texts) == 1:
        return next(iter(texts))
    return "; ".join(f"{', '.join(t)}: {text}" for text, t in texts.items())


def horizons_text(version: str) -> str:
    """'120 s straighten, 150 s traverse, 250 s stow': the tasks' horizons, from the registry."""
    return ", ".join(f"{get_task(load_suite(t, suite_conditions(version)[0], version).env_id).episode_time:g} s {t}"
                     for t in suite_tasks(version))


def learned_text(summaries: list[dict[str, Any]], version: str) -> str:
    """The learned agents of the results (controllers that are not CONTROLLERS), with their tasks."""
    agents = [c for c in controller_order(summaries) if c not in CONTROLLERS]
    if not agents:
        return ("none in these results (no policy in agents/pretrained was trained on a task of the suite's task "
                "version when they were run; benchmarks/leaderboard.py skips the others with a note)")
    items = []
    for a in agents:
        on = task_order([s for s in summaries if s["controller"] == a], version)
        items.append(f"`{a}` ({', '.join(on)})")
    return ", ".join(items)


def plots_table(summaries: list[dict[str, Any]], version: str) -> str:
    """Markdown table of the DOC_PLOTS runs that are in the results (paths relative to docs/)."""
    lines = ["| run | distributions | worst episode |", "|---|---|---|"]
    shown = [(c, t, s) for c, t, s in DOC_PLOTS if find_summary(summaries, c, t, s) is not None]
    for ctrl, task, cond in shown:
        files = [f"img/{doc_plot_name(ctrl, task, cond, kind, version)}" for kind in ("distributions", "worst_episode")]
        lines.append(f"| {ctrl}, {task}, {cond.replace('_', ' ')} | ![]({files[0]}) | ![]({files[1]}) |")
    return "\n".join(lines) if shown else "(none of the runs whose plots the page shows is in these results)"


def page_values(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str,
                pid_gains: str | None = None) -> dict[str, str]:
    """Every placeholder of the v4 template: generated tables and reports, and the numbers the prose quotes,
    computed from the summaries and their episode rows."""
    episodes = [s["episodes"] for s in summaries]
    walls = [s["wall_time_s"] for s in summaries if s.get("wall_time_s") is not None]
    limits = [s.get("rsd_force_limit_kN", 25.0) for s in summaries]
    budgets = [s["force_budget_kN"] for s in summaries if s.get("force_budget_kN") is not None]
    fraction = float(read_suite_file(version).get("force_budget_fraction", 0.6))
    limit = max(limits) if limits else float("nan")
    budget = max(budgets) if budgets else fraction * limit
    cells = floor_cells(summaries, version)
    lowest = min(cells, key=lambda c: c["share"]) if cells else None
    highest_floor = max(cells, key=lambda c: c["max_kN"]) if cells else None
    lqr_calm = find_summary(summaries, "lqr", "straighten", "calm")
    op_calm = find_summary(summaries, "operator", "straighten", "calm")
    return {
        "version": version,
        "task_version": str(read_suite_file(version).get("task_version", 0)),
        "tasks": ", ".join(suite_tasks(version)),
        "episodes": span(episodes),
        "batch": span(min(DEFAULT_BATCH, n) for n in episodes),
        "force_limit_kN": span(limits),
        "force_budget_kN": span(budgets) if budgets else f"{budget:g}",
        "budget_pct": f"{100 * fraction:.0f}",
        "margin_kN": f"{limit - budget:g}",
        "margin_pct": f"{100 * (limit - budget) / limit:.0f}",
        "cost_budgets": cost_budgets_text(version),
        "cost_terms": cost_terms_text(version),
        "horizons": horizons_text(version),
        "conditions_list": conditions_list(version),
        "n_conditions": number_word(len(suite_conditions(version))),
        "learned_agents": learned_text(summaries, version),
        "leaderboard_tables": leaderboard_tables(summaries, plots, version),
        "ranking_table": ranking_table(summaries, version),
        "overview_table": overview_table(summaries, version),
        "floor_table": floor_table(cells),
        "floor_share_span": span((100 * c["share"] for c in cells), "{:.0f} %"),
        "floor_lowest": f"{lowest['task']} / {lowest['suite']}, {100 * lowest['share']:.0f} %" if lowest else "n/a",
        "floor_highest": (f"{highest_floor['max_kN']:.1f} kN ({highest_floor['task']} / {highest_floor['suite']})"
                          if highest_floor else "n/a"),
        "plots_table": plots_table(summaries, version),
        "pid_gains": pid_gains_text() if pid_gains is None else pid_gains,
        "lqr_report": lqr,
        "lqr_straighten_calm_success": f"{100 * lqr_calm['success_rate']:.0f}" if lqr_calm else "n/a",
        "operator_straighten_calm_at_limit": str(op_calm["force_limit_episodes"]) if op_calm else "n/a",
        "wall_range": span(walls, "{:.0f}"),
        "wall_total_min": f"{sum(walls) / 60:.0f}" if walls else "n/a",
    }  # fmt: skip


def render(summaries: list[dict[str, Any]], *, plots: list[str], lqr: str, version: str = VERSION,
           template: Path | None = None, pid_gains: str | None = None) -> str:
    """The markdown page: the template filled with `page_values`."""
    template = TEMPLATE if template is None else template
    values = page_values(summaries, plots=plots, lqr=lqr, version=version, pid_gains=pid_gains)
    return fill_template(read_template(template), values, source=str(template)).rstrip() + "\n"
