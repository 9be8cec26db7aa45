"""Outputs of `heliman validate`: each case's files and figures in the run folder, summary.json, and the
validation page (validation.md and img/validation/*.png in a docs folder).

The page's prose lives in markdown templates in the repository's docs/templates/validation/ (page.md, the
fixed text around the tables; section.md, one case's section; caseN.md, the discussion of case N); the
code fills their named placeholders ({name} or {name:spec}, str.format_map) with the numbers of the run.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..._version import __version__
from ...io import atomic_file, write_columns_csv, write_json
from ...model.params import ParameterError
from ...view.plots import plot_paper_figures
from .cases import AXLE_FRICTION_MU, CASES, TITLES, CaseResult, History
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
    overlay = result.extras.get("axle_friction") if n == 1 else None
    extra = ("tail_probe_fy", "tail probe force (kN)", 1e-3) if n == 6 else ("probe_fy", "probe force y, deck "
                                                                             "frame (kN)", 1e-3)
    plot_paper_figures(result.history, result.tire_names, path, title=TITLES[n], overlay=overlay,
                       overlay_label=f"with axle friction Eq 42, mu_a = {AXLE_FRICTION_MU}", extra=extra)


def plot_balance(h: History, path: Path) -> None:
    """Fig 23 analogue: the main tire deflections (mm) balancing out with float."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
    ax.plot(h["t"], h["main_left_dy"] * 1e3, label="main_left")
    ax.plot(h["t"], h["main_right_dy"] * 1e3, label="main_right")
    ax.plot(h["t"], -h["main_right_dy"] * 1e3, ":", label="-main_right")
    ax.set(xlabel="time (s)", ylabel="lateral deflection (mm)",
           title="Balancing of unequal main tire deflections (Fig 23), float on")
    ax.grid(True, alpha=0.3)
    ax.legend()
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    plt.close(fig)


def figure_names(result: CaseResult) -> list[str]:
    """The file names of a case's figures: caseN.png, and case1_balance.png with the balance run."""
    return [f"case{result.number}.png"] + (["case1_balance.png"] if "balance" in result.extras else [])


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


def _summary_row(r: CaseResult) -> str:
    """A case's row of the summary table: peak probe force, heading change, final castor, checks passed."""
    s = r.summary
    ok = sum(c.passed for c in r.checks)
    return (f"| {TITLES[r.number]} | {s['peak_probe_force_kN']:.1f} kN at {s['peak_probe_force_time_s']:.1f} s "
            f"| {s['initial_heading_deg']:.1f} -> {s['final_heading_deg']:.2f} deg "
            f"| {s['final_castor_deg']:.1f} deg | {ok}/{len(r.checks)} pass |")


def _section(r: CaseResult, img: str) -> str:
    """A case's section of the page: title, scenario, figures, discussion, checks table."""
    alt = {f"case{r.number}.png": f"case {r.number}", "case1_balance.png": "case 1 balance"}
    figures = "\n\n".join(f"![{alt[name]}]({img}/{name})" for name in figure_names(r))
    checks = "\n".join(f"| {_cell(c.text)} | {_cell(c.value)} | {'pass' if c.passed else '**FAIL**'} |"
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

