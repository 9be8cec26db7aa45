"""Bench outputs: episodes.csv, summary.json, summary.md (markdown table) and plots (matplotlib, Agg):
distributions.png (histograms over the suite) and worst_episode.png (the worst episode's trajectory)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_file, write_json
from ..model.geometry import obstacle_segments, outline_corners
from .metrics import EPISODE_COLUMNS, cost_columns, cost_names_of

SUMMARY_ROWS = (
    ("success_rate", "success rate", "{:.0%}"),
    ("mean_time_s", "time to complete, mean (s)", "{:.1f}"),
    ("p95_time_s", "time to complete, p95 (s)", "{:.1f}"),
    ("peak_probe_force_kN", "peak probe force (kN)", "{:.1f}"),
    ("peak_probe_force_pct", "peak probe force (% of RSD limit)", "{:.0f}"),
    ("mean_peak_probe_force_kN", "peak probe force, mean over episodes (kN)", "{:.1f}"),
    ("force_limit_episodes", "episodes reaching the RSD force limit", "{}"),
    ("peak_side_force_ratio", "peak tire side-force ratio", "{:.2f}"),
    ("mean_sliding_time_s", "tire sliding time, mean (s)", "{:.2f}"),
    ("travel_limit_hits", "travel-limit hits (total)", "{}"),
    ("lock_side_load_exceedances", "lock side-load exceedances (total)", "{}"),
    ("min_clearance_m", "minimum outline clearance (m)", "{:.2f}"),
    ("mean_control_effort", "control effort, mean (s)", "{:.1f}"),
    ("cost", "cumulative cost, mean per episode", "{:.1f}"),
    ("episode_cost_s", "episode cost (s of constraint violation), mean", "{:.2f}"),
    ("episodes_over_budget", "episodes over the task's cost budget", "{}"),
    ("mean_return", "return, mean", "{:.1f}"),
)


def fmt(value: Any, pattern: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return pattern.format(value)


def write_episodes_csv(path: Path, episodes: list[dict[str, Any]]) -> None:
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(EPISODE_COLUMNS)
        for e in episodes:
            row = []
            for k in EPISODE_COLUMNS:
                v = e.get(k)
                if isinstance(v, float):
                    row.append("nan" if not math.isfinite(v) else f"{v:.6g}")
                else:
                    row.append(v)
            w.writerow(row)


def write_costs_csv(path: Path, episodes: list[dict[str, Any]], budget: float | None) -> None:
    """costs.csv: per episode the episode cost (s), whether it is over the task's budget, and its terms."""
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        names = cost_names_of(episodes)
        w.writerow(cost_columns(names))
        for e in episodes:
            cost = e.get("episode_cost_s", 0.0)
            over = "" if budget is None else bool(cost > budget + 1e-9)
            w.writerow([e["episode"], e["seed"], f"{cost:.6g}", over,
                        *(f"{e.get(f'cost_{t}_s', 0.0):.6g}" for t in names)])


def violations_markdown(summary: dict[str, Any]) -> str:
    """The constraint-violation report of a summary: per cost term the episodes that violated it and the
    mean and largest violation time."""
    terms = summary.get("constraint_violations") or {}
    if not terms:
        return ""
    budget = summary.get("cost_budget_s")
    lines = [f"Constraint violations (cost budget {fmt(budget, '{:g}')} s of violation per episode; "
             f"{fmt(summary.get('episodes_over_budget'), '{}')} of {summary['episodes']} episodes over it):", "",
             "| constraint | episodes violating | mean time (s) | largest (s) |", "|---|---|---|---|"]
    for t, v in terms.items():
        lines.append(f"| {t.replace('_', ' ')} | {v['episodes']} | {v['mean_s']:.2f} | {v['max_s']:.2f} |")
    return "\n".join(lines) + "\n"


def read_episodes_csv(path: Path) -> list[dict[str, Any]]:
    ints = {"episode", "seed", "steps", "force_limit_steps", "travel_limit_hits", "lock_side_load_exceedances"}
    out = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            e: dict[str, Any] = {}
            for k, v in row.items():
                if k in ("success", "safe_success"):
                    e[k] = v == "True"
                elif k == "failure":
                    e[k] = v
                elif k in ints:
                    e[k] = int(v)
                else:
                    e[k] = float(v)
            out.append(e)
    return out


def summary_markdown(summary: dict[str, Any]) -> str:
    head = (f"# {summary['controller']} on {summary['task']} / {summary['suite']} "
            f"(suite {summary.get('suite_version', '?')}, {summary['episodes']} episodes)\n\n")
    lines = ["| metric | value |", "|---|---|"]
    for key, label, pattern in SUMMARY_ROWS:
        lines.append(f"| {label} | {fmt(summary.get(key), pattern)} |")
    fails = summary.get("failures") or {}
    lines.append(f"| failures | {', '.join(f'{k}: {v}' for k, v in sorted(fails.items())) or 'none'} |")
    report = violations_markdown(summary)
    return head + "\n".join(lines) + "\n" + ("\n" + report if report else "")


def write_outputs(out: Path, result: Any, plots: bool = True) -> None:
    """Write every bench output of a BenchResult into folder `out`."""
    out = Path(out)
    write_episodes_csv(out / "episodes.csv", result.episodes)
    write_costs_csv(out / "costs.csv", result.episodes, result.summary.get("cost_budget_s"))
    write_json(out / "summary.json", result.summary)
    with atomic_file(out / "summary.md") as tmp:
        tmp.write_text(summary_markdown(result.summary))
    if plots:
        plot_distributions(result.episodes, result.summary, out / "distributions.png")
        worst = result.worst()
        if worst is not None and worst["episode"] in result.traces:
            plot_episode(result.traces[worst["episode"]], worst, result.summary, out / "worst_episode.png",
                         deck=result.deck, aircraft=result.aircraft)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def distributions_figure(episodes: list[dict[str, Any]], summary: dict[str, Any]) -> Any:
    """The figure of distributions.png: a histogram per metric over the suite (episode counts, whole
    numbers on the axis); a metric with one value for every episode (a cost of 0 throughout) is said in
    words, as is one with no value (no success: no time to complete)."""
    plt = _plt()
    from matplotlib.ticker import MaxNLocator

    fig, axes = plt.subplots(2, 3, figsize=(13, 7), constrained_layout=True)
    limit = summary.get("rsd_force_limit_kN", 25.0)

    def note(ax, text):
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.3")
        ax.set_yticks([])

    def hist(ax, key, label, vline=None, empty="no episode has a value"):
        v = np.asarray([e[key] for e in episodes], dtype=float)
        v = v[np.isfinite(v)]
        ax.set(xlabel=label, ylabel="episodes")
        ax.grid(True, alpha=0.3)
        if not v.size:
            note(ax, empty)
            return
        lo, hi = float(v.min()), float(v.max())
        if hi - lo <= 1e-9 * max(1.0, abs(lo), abs(hi)):  # one value for every episode: no distribution to draw
            note(ax, f"all {v.size} episodes: {lo:.4g}")
            return
        ax.hist(v, bins=min(30, max(5, v.size // 3)), range=(lo, hi), color="C0", alpha=0.8)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if vline is not None:
            ax.axvline(vline, color="C3", ls="--", label="limit")
            ax.legend()

    hist(axes[0, 0], "time_to_complete_s", "time to complete (s), successes", empty="no episode succeeded")
    hist(axes[0, 1], "peak_probe_force_kN", "peak probe force (kN)", vline=limit)
    hist(axes[0, 2], "peak_side_force_ratio", "peak tire side-force ratio", vline=1.0)
    hist(axes[1, 0], "min_clearance_m", "minimum outline clearance (m)", vline=0.0)
    hist(axes[1, 1], "cost", "cumulative cost")
    ax = axes[1, 2]
    outcomes: dict[str, int] = {"success": sum(e["success"] for e in episodes)}
    for e in episodes:
        if not e["success"]:
            outcomes[e["failure"]] = outcomes.get(e["failure"], 0) + 1
    ax.bar(list(outcomes), list(outcomes.values()), color=["C2"] + ["C3"] * (len(outcomes) - 1))
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set(ylabel="episodes", title="outcome")
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{summary['controller']} on {summary['task']} / {summary['suite']}: "
                 f"{summary['success_rate']:.0%} success over {summary['episodes']} episodes")
    return fig


def plot_distributions(episodes: list[dict[str, Any]], summary: dict[str, Any], path: Path) -> None:
    fig = distributions_figure(episodes, summary)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    _plt().close(fig)


def _outline(ax, deck: Any) -> None:
    """The deck's boundary (geometry.obstacle_segments) and the deck's forward edge, in plot axes."""
    if deck is None:
        return
    kw = {"color": "0.3", "lw": 1.0}
    for x0, y0, x1, y1 in obstacle_segments(deck):
        ax.plot([x0, x1], [y0, y1], **kw)


def plot_episode(trace: dict[str, np.ndarray], episode: dict[str, Any], summary: dict[str, Any], path: Path,
                 deck: Any = None, aircraft: Any = None) -> None:
    """Trajectory of one episode: ground track (with outlines), heading and castor, probe force, side-force
    ratio, RSD commands."""
    plt = _plt()
    t = trace["t"]
    fig, axes = plt.subplots(3, 2, figsize=(13, 10), constrained_layout=True)
    ax = axes[0, 0]
    _outline(ax, deck)
    ax.plot(trace["x"], trace["y"], label="c.m.")
    ax.plot(trace["claw_x"], trace["claw_y"], "--", label="RSD claw")
    if aircraft is not None and len(t):
        for k in np.unique(np.linspace(0, len(t) - 1, 6).astype(int)):
            corners = outline_corners(trace["x"][k], trace["y"][k], trace["heading"][k], aircraft)
            closed = np.vstack([corners, corners[:1]])
            ax.plot(closed[:, 0], closed[:, 1], color="C2", lw=0.6, alpha=0.7)
    ax.set(xlabel="deck x (m)", ylabel="deck y (m)", title="ground track (folded outline every 1/5 of the episode)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best")
    ax = axes[0, 1]
    ax.plot(t, np.degrees(trace["heading"]), label="heading")
    castor = np.degrees(np.arctan2(np.sin(trace["castor"]), np.cos(trace["castor"])))
    ax.plot(t, castor, label="castor angle")
    ax.plot(t, 10 * trace["locked"], ":", label="castor locked (x10)")
    ax.set(xlabel="time (s)", ylabel="deg", title="heading and castor")
    ax.legend()
    ax = axes[1, 0]
    ax.plot(t, trace["probe_force"] / 1e3, label="|F| probe")
    ax.plot(t, trace["probe_fy_h"] / 1e3, label="F_y (helicopter)")
    ax.axhline(summary.get("rsd_force_limit_kN", 25.0), color="C3", ls="--", label="RSD limit")
    ax.set(xlabel="time (s)", ylabel="kN", title="probe force")
    ax.legend()
    ax = axes[1, 1]
    ax.plot(t, trace["side_force_ratio"], label="max tire |F_y| / mu F_z")
    ax.axhline(1.0, color="C3", ls="--", label="sliding")
    ax.set(xlabel="time (s)", ylabel="-", title="tire side force")
    ax.legend()
    ax = axes[2, 0]
    ax.plot(t, trace["cmd_vx"], label="fore-aft command")
    ax.plot(t, trace["cmd_vy"], label="lateral command")
    ax.plot(t, trace["float"], ":", label="float")
    ax.set(xlabel="time (s)", ylabel="normalised", title="RSD commands")
    ax.legend()
    ax = axes[2, 1]
    ax.plot(t, trace["y"], label="c.m. y")
    ax.plot(t, trace["clearance"], label="outline clearance")
    ax.set(xlabel="time (s)", ylabel="m", title="lateral position and clearance")
    ax.legend()
    for a in axes.flat:
        a.grid(True, alpha=0.3)
    outcome = "success" if episode["success"] else episode["failure"]
    fig.suptitle(f"worst episode of {summary['controller']} on {summary['task']} / {summary['suite']}: "
                 f"episode {episode['episode']} (seed {episode['seed']}), {outcome}, cost {episode['cost']:.0f}")
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    plt.close(fig)


def campaign_figure(jobs: list[dict[str, Any]]) -> Any:
    """The figure of a campaign's comparison.png: per task a row of two grouped bar charts, the success
    rate and the peak probe force of each controller (bars side by side) under each condition (groups); a
    run not done is left out, a task none of whose runs is done gets no row."""
    plt = _plt()
    done = [j for j in jobs if j.get("done") and j.get("result")]
    tasks = list(dict.fromkeys(j["task"] for j in done))
    controllers = list(dict.fromkeys(j["controller"] for j in done))
    fig, axes = plt.subplots(max(1, len(tasks)), 2, figsize=(12, 3.4 * max(1, len(tasks))), squeeze=False,
                             constrained_layout=True)
    width = 0.8 / max(1, len(controllers))
    for row, task in zip(axes, tasks):
        runs = [j for j in done if j["task"] == task]
        conditions = list(dict.fromkeys(j["suite"] for j in runs))
        x = np.arange(len(conditions))
        for c, ctrl in enumerate(controllers):
            by = {j["suite"]: j["result"] for j in runs if j["controller"] == ctrl}
            if not by:
                continue
            at = [x[k] - 0.4 + width * (c + 0.5) for k, s in enumerate(conditions) if s in by]
            success = [100 * by[s]["success_rate"] for s in conditions if s in by]
            peak = [by[s]["peak_probe_force_kN"] for s in conditions if s in by]
            bars = row[0].bar(at, success, width, label=ctrl, color=f"C{c % 10}")
            row[0].bar_label(bars, fmt="%.0f", fontsize=7)  # a 0 % bar reads too
            bars = row[1].bar(at, peak, width, label=ctrl, color=f"C{c % 10}")
            row[1].bar_label(bars, fmt="%.1f", fontsize=7)
        for ax, label in zip(row, ("success (% of episodes)", "peak probe force (kN)")):
            ax.set_xticks(x, conditions)
            ax.set(ylabel=label, title=f"{task}: {label.split(' (')[0]}")
            ax.grid(True, axis="y", alpha=0.3)
        row[0].set_ylim(0, 112)
        row[1].legend(fontsize=8, loc="best")
    if not tasks:
        axes[0, 0].text(0.5, 0.5, "no run done", transform=axes[0, 0].transAxes, ha="center")
    fig.suptitle("Campaign: success and peak probe force per controller and condition")
    return fig


def plot_campaign(jobs: list[dict[str, Any]], path: Path) -> None:
    """comparison.png of a campaign folder (campaign_figure), written atomically."""
    fig = campaign_figure(jobs)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    _plt().close(fig)
