"""Outputs of `heliman validate`: each case's files and figures in the run folder, summary.json, and the
validation page (validation.md and img/validation/*.png in a docs folder).

The page's prose lives in markdown templates in the repository's docs/templates/validation/ (page.md, the
fixed text around the tables; section.md, one case's section; caseN.md, the discussion of case N); the
code fills their named placeholders ({name} or {name:spec}, str.format_map) with the numbers of the run.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from ..._version import __version__
from ...io import atomic_file, write_columns_csv, write_json
from ...model.params import ParameterError
from ...view.plots import plot_paper_figures
from .cases import AXLE_FRICTION_MU, CASES, KINDS, TITLES, CaseResult, History
from .discussion import discussion_values
from .verification import VerificationRow

TEMPLATE_DIR = Path(__file__).resolve().parents[3] / "docs" / "templates" / "validation"
"""The page templates, found relative to this package in a source checkout (an installed wheel has no
docs/, so there --docs cannot be used)."""

TEMPLATES = ("page.md", "section.md", *(f"case{n}.md" for n in CASES))


# ------------------------------------------------------------------------------------------------ figures
def plot_case(result: CaseResult, path: Path) -> None:
    """The quantities the paper plots for a case (Figs 19-25), with case 1's Eq 42 run overlaid."""
    n = result.number
    overlay = result.extras.get("axle") if n == 1 else None
    extra = ("tail_probe_fy", "tail probe force (kN)", 1e-3) if n == 6 else ("probe_fy", "probe force y, deck "
                                                                             "frame (kN)", 1e-3)
    plot_paper_figures(result.history, result.tire_names, path, title=TITLES[n], overlay=overlay,
                       overlay_label=f"with axle friction Eq 42, mu_a = {AXLE_FRICTION_MU}", extra=extra)


def _figure(width: float, height: float, rows: int = 1, cols: int = 1) -> tuple[Any, Any, Any]:
    """(pyplot, figure, axes) for a validation figure (Agg backend)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt, *plt.subplots(rows, cols, figsize=(width, height), constrained_layout=True)


def _save(plt: Any, fig: Any, path: Path) -> None:
    """Write a figure as PNG, atomically, and close it."""
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    plt.close(fig)


def plot_balance(h: History, path: Path) -> None:
    """Fig 23 analogue: the main tire deflections (mm) balancing out with float."""
    plt, fig, ax = _figure(7, 3.6)
    ax.plot(h["t"], h["main_left_dy"] * 1e3, label="main_left")
    ax.plot(h["t"], h["main_right_dy"] * 1e3, label="main_right")
    ax.plot(h["t"], -h["main_right_dy"] * 1e3, ":", label="-main_right")
    ax.set(xlabel="time (s)", ylabel="lateral deflection (mm)",
           title="Balancing of unequal main tire deflections (Fig 23), float on")
    ax.grid(True, alpha=0.3)
    ax.legend()
    _save(plt, fig, path)


def plot_case2_runs(result: CaseResult, path: Path) -> None:
    """Case 2's runs, floated and held (claw along the heading, its path 1 deg off): the probe force in the
    helicopter frame, y (the side load) and x, without and with Eq 42 (dashed)."""
    plt, fig, axes = _figure(12, 4.2, 1, 2)
    runs = (("floated", result.history, result.extras["axle"]),
            ("held, along the heading", result.extras["held"], result.extras["held_axle"]),
            ("held, 1 deg off", result.extras["misaligned"], result.extras["misaligned_axle"]))
    for k, (label, base, axle) in enumerate(runs):
        color = f"C{k}"
        axes[0].plot(base["t"], base["probe_fy_h"] / 1e3, color=color, label=label)
        axes[1].plot(base["t"], base["probe_fx_h"] / 1e3, color=color, label=label)
        axes[1].plot(axle["t"], axle["probe_fx_h"] / 1e3, "--", color=color, label=f"{label}, Eq 42")
    axes[0].set(xlabel="time (s)", ylabel="probe force y, helicopter (kN)", title="Side load, case 2's runs")
    axes[1].set(xlabel="time (s)", ylabel="probe force x, helicopter (kN)",
                title=f"x force without and with Eq 42 (mu_a = {AXLE_FRICTION_MU})")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    _save(plt, fig, path)


def figure_names(result: CaseResult) -> list[str]:
    """The file names of a case's figures: caseN.png, case1_balance.png with the balance run and
    case2_runs.png with case 2's runs without float."""
    names = [f"case{result.number}.png"]
    if "balance" in result.extras:
        names.append("case1_balance.png")
    if "misaligned_axle" in result.extras:
        names.append("case2_runs.png")
    return names


# ------------------------------------------------------------------------------------------------ run folder
def write_case_outputs(folder: Path, result: CaseResult) -> None:
    """folder/caseN/: history.csv (and NAME_history.csv of each extra run), meta.json and the figures."""
    sub = folder / f"case{result.number}"
    sub.mkdir(parents=True, exist_ok=True)
    write_columns_csv(sub / "history.csv", result.history)
    for name, h in result.extras.items():
        write_columns_csv(sub / f"{name}_history.csv", h)
    write_json(sub / "meta.json", {
        "heliman_version": __version__, "case": result.number, "title": TITLES[result.number],
        "scenario": result.scenario.source, "dt": result.scenario.dt,
        "control_period": result.scenario.control_period, "output_interval": result.scenario.output_interval,
        "seed": result.scenario.seed, "summary": result.summary,
        "checks": [{"text": c.text, "value": c.value, "passed": c.passed} for c in result.checks],
    })
    plot_case(result, sub / f"case{result.number}.png")
    if "balance" in result.extras:
        plot_balance(result.extras["balance"], sub / "case1_balance.png")
    if "misaligned_axle" in result.extras:
        plot_case2_runs(result, sub / "case2_runs.png")


def write_summary(folder: Path, results: list[CaseResult], rows: list[VerificationRow], short: bool) -> None:
    """folder/summary.json: every case's summary and checks, every verification row."""
    write_json(folder / "summary.json", {
        "heliman_version": __version__, "short": short,
        "cases": {r.number: {"summary": r.summary, "checks": [c.__dict__ for c in r.checks]} for r in results},
        "verification": [{**v.__dict__, "error": v.error, "passed": v.passed} for v in rows],
    })


# ------------------------------------------------------------------------------------------------ page
def template_folder() -> Path:
    """The folder of the page templates; ParameterError naming what is missing when it is incomplete."""
    folder = TEMPLATE_DIR
    if not folder.is_dir():
        raise ParameterError(f"--docs needs the page templates, and their folder {folder} does not exist (they "
                         "are in the source repository's docs/templates/validation, not in an installed "
                         "package); without --docs the runs still go to --out")
    missing = [name for name in TEMPLATES if not (folder / name).is_file()]
    if missing:
        raise ParameterError(f"--docs: page templates missing in {folder}: {', '.join(missing)}")
    return folder


def render(name: str, values: dict[str, object]) -> str:
    """Template `name` with its placeholders filled (the file's final newline dropped)."""
    path = template_folder() / name
    try:
        text = path.read_text(encoding="utf-8").removesuffix("\n")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"template {path}: cannot be read as UTF-8 text: {exc}") from None
    try:
        return text.format_map(values)
    except (KeyError, ValueError, IndexError) as exc:
        raise ParameterError(f"template {path}: no value or a bad format for the placeholder {exc}") from None


def _cell(text: str) -> str:
    """Text for a markdown table cell (a literal | would split the cell)."""
    return text.replace("|", "\\|")


def _kind_count(r: CaseResult, kind: str) -> str:
    """'passed/total' of a case's checks of one kind, or '-' if it has none."""
    checks = [c for c in r.checks if c.kind == kind]
    return f"{sum(c.passed for c in checks)}/{len(checks)}" if checks else "-"


def _summary_row(r: CaseResult) -> str:
    """A case's row of the summary table: peak probe force, heading change, final castor, checks passed by
    kind."""
    s = r.summary
    counts = " | ".join(_kind_count(r, kind) for kind in KINDS)
    return (f"| {TITLES[r.number]} | {s['peak_probe_force_kN']:.1f} kN at {s['peak_probe_force_time_s']:.1f} s "
            f"| {s['initial_heading_deg']:.1f} -> {s['final_heading_deg']:.2f} deg "
            f"| {s['final_castor_deg']:.1f} deg | {counts} |")


def _section(r: CaseResult, img: str) -> str:
    """A case's section of the page: title, scenario, figures, discussion, checks table."""
    alt = {f"case{r.number}.png": f"case {r.number}", "case1_balance.png": "case 1 balance",
           "case2_runs.png": "case 2 runs"}
    figures = "\n\n".join(f"![{alt[name]}]({img}/{name})" for name in figure_names(r))
    checks = "\n".join(f"| {_cell(c.text)} | {c.kind} | {_cell(c.value)} | {'pass' if c.passed else '**FAIL**'} |"
                       for c in r.checks)
    return render("section.md", {"title": TITLES[r.number], "description": r.scenario.description,
                                 "figures": figures, "discussion": render(f"case{r.number}.md",
                                                                          discussion_values(r)),
                                 "check_rows": checks})


def render_page(results: list[CaseResult], rows: list[VerificationRow], img: str) -> str:
    """The validation page's markdown; `img` is the figures' folder relative to the page."""
    verification = "\n".join(f"| {v.quantity} | {v.unit} | {v.hand:.6g} | {v.model:.6g} | {v.error:.1e} "
                             f"| {v.tolerance:.0e} | {v.how} |" for v in rows)
    return render("page.md", {
        "summary_rows": "\n".join(_summary_row(r) for r in results),
        "case_sections": "\n\n".join(_section(r, img) for r in results),
        "verification_rows": verification,
    }) + "\n"


def write_docs(docs: Path, folder: Path, results: list[CaseResult], rows: list[VerificationRow]) -> Path:
    """docs/validation.md and docs/img/validation/*.png (copied from the run folder); returns the page."""
    img = docs / "img" / "validation"
    page = docs / "validation.md"
    text = render_page(results, rows, "img/validation")  # before writing anything: a bad template fails
    img.mkdir(parents=True, exist_ok=True)
    for r in results:
        for name in figure_names(r):
            with atomic_file(img / name) as tmp:
                shutil.copyfile(folder / f"case{r.number}" / name, tmp)
    with atomic_file(page) as tmp:
        tmp.write_text(text)
    return page

