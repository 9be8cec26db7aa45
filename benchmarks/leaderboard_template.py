"""The page templates of the leaderboard (docs/templates/benchmarks*.md): string.Template texts whose
`$name` placeholders are generated tables and numbers computed from a results file. Shared by the current
page (benchmarks/leaderboard.py) and the pages of the earlier suite versions (benchmarks/leaderboard_legacy.py).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from string import Template

ROOT = Path(__file__).resolve().parents[1]
TEMPLATES = ROOT / "docs" / "templates"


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


def read_template(path: Path) -> str:
    """The template's text without its leading `<!-- ... -->` note to editors."""
    text = path.read_text()
    if text.startswith("<!--"):
        text = text[text.index("-->") + 3 :].lstrip("\n")
    return text


def span(values: Iterable[float], spec: str = "{:g}") -> str:
    """'a' if every value formats the same, else 'lo-hi'; 'n/a' for none."""
    vals = list(values)
    if not vals:
        return "n/a"
    lo, hi = spec.format(min(vals)), spec.format(max(vals))
    return lo if lo == hi else f"{lo}-{hi}"


NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven",
                "twelve")


def number_word(n: int) -> str:
    """'three' for 3 (up to twelve), the digits above."""
    return NUMBER_WORDS[n] if 0 <= n < len(NUMBER_WORDS) else str(n)


def lqr_report() -> str:
    """The LQR baseline's poles and margins table (a note if python-control is missing)."""
    try:
        from baselines.lqr import load_lqr_settings, report
    except ImportError as exc:  # python-control missing
        return f"(python-control not available: {exc})"
    return report(load_lqr_settings(None))


def pid_gains_text() -> str:
    """The PID baseline's configuration file, as shown on the page."""
    return (ROOT / "baselines" / "configs" / "pid.toml").read_text().strip()
