"""The leaderboard page (benchmarks/leaderboard.py): docs/templates/benchmarks.md filled from summaries."""

from __future__ import annotations

import importlib.util
import json
import re
from typing import Any

import pytest

from tests import ROOT

_spec = importlib.util.spec_from_file_location("leaderboard", ROOT / "benchmarks" / "leaderboard.py")
LB = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(LB)
from benchmarks import leaderboard_legacy as LEGACY  # noqa: E402  (leaderboard.py put ROOT on sys.path)

GOLDEN = ROOT / "tests" / "benchmarks" / "golden"
LQR_MARK, PID_MARK = "LQR REPORT (baselines.lqr)", "PID GAINS (baselines/configs/pid.toml)"
"""What the golden pages hold in place of the two parts that are not read from the results file."""


def fake(ctrl: str, task: str, suite: str, **values: Any) -> dict[str, Any]:
    """A summary with every key the page reads; 10 episodes, all successful unless values say otherwise."""
    s = {
        "controller": ctrl, "task": task, "suite": suite, "episodes": 10, "success_rate": 1.0, "failures": {},
        "mean_time_s": 40.0, "p95_time_s": 50.0, "peak_probe_force_kN": 5.0, "peak_probe_force_pct": 20.0,
        "force_limit_episodes": 0, "peak_side_force_ratio": 0.1, "mean_sliding_time_s": 0.0,
        "travel_limit_hits": 0, "lock_side_load_exceedances": 0, "min_clearance_m": 0.5,
        "mean_control_effort": 20.0, "cost": 0.0, "rsd_force_limit_kN": 25.0, "wall_time_s": 5.0,
    }  # fmt: skip
    s.update(values)
    return s


SUMMARIES = [
    fake("pid", "straighten", "calm", peak_probe_force_pct=31.2, wall_time_s=3.2),
    fake("pid", "straighten", "sea_state", peak_probe_force_pct=77.4),
    fake("pid", "traverse", "calm"),
    fake("pid", "traverse", "sea_state", peak_probe_force_pct=70.0),
    fake("lqr", "straighten", "calm", success_rate=0.9, failures={"timeout": 1}, peak_probe_force_pct=44.6),
    fake("lqr", "straighten", "sea_state", peak_probe_force_pct=88.1),
    fake("operator", "straighten", "calm", force_limit_episodes=7, peak_probe_force_kN=25.0,
         peak_probe_force_pct=100.0, wall_time_s=9.4),
]


def render(**kw: Any) -> str:
    return LB.render(SUMMARIES, plots=["leaderboard_straighten.png"], lqr="LQR POLES TABLE", version="v9", **kw)


def test_every_placeholder_is_filled_from_the_summaries():
    template = LB.read_template()
    values = LB.page_values(SUMMARIES, plots=[], lqr="", version="v9")
    assert LB.placeholders(template) == set(values)  # no placeholder without a value, no value unused
    page = render()
    assert "$" not in page and not re.search(r"\{\w+\}", page)
    assert not page.startswith("<!--") and page.startswith("# Benchmarks")
    for text in (
        "(suite v9)", "`benchmarks/results/leaderboard_v9.json`", "on the 10 seeded scenarios",
        "(10 aircraft in one batched plant)", "at its 25 kN force limit", "Across all four suites",
        "up to about 77 % (PID) and 88 % (LQR)", "at most 31 % (PID) and\n  45 % (LQR) of the limit",
        "with it, 90 % without", "with float 7 in the leaderboard run", "A 10-episode suite takes 3-9 s",
        "LQR POLES TABLE", "![straighten leaderboard](img/leaderboard_straighten.png)", "### traverse",
        "| lqr | calm | 90% |", "| pid on straighten / calm: success >= 90% | 100% | yes |",
        "| pid on traverse / calm: success >= 95% | 100% | yes |", LB.pid_gains_text(),
    ):  # fmt: skip
        assert text in page, text
    assert "### stow" not in page and "![traverse leaderboard]" not in page


def test_a_placeholder_without_a_value_is_a_clear_error(tmp_path):
    with pytest.raises(LB.TemplateError, match=r"page\.md: no value for placeholder\(s\) \$b, \$c"):
        LB.fill_template("$a, $b and ${c}; $$5", {"a": "1"}, source="page.md")
    assert LB.fill_template("$a, ${a}b; $$5", {"a": "1"}) == "1, 1b; $5"
    with pytest.raises(LB.TemplateError, match="Invalid placeholder"):
        LB.fill_template("costs $5", {})
    bad = tmp_path / "benchmarks.md"
    bad.write_text("<!-- $ignored -->\n# Page\n\n$targets_table\n\n$not_computed\n")
    with pytest.raises(LB.TemplateError, match=r"benchmarks\.md: no value for placeholder\(s\) \$not_computed$"):
        render(template=bad)


def test_the_campaign_file_is_the_leaderboard_and_the_page_regenerates_from_a_campaign(tmp_path):
    from heliman_env.bench.campaign import load_campaign, run_campaign

    jobs, _ = load_campaign(ROOT / "benchmarks" / "campaigns" / "leaderboard.toml")
    expected = LB.leaderboard_jobs(list(LB.CONTROLLERS), list(LB.leaderboard_tasks()), list(LB.SUITES), None, "v2")
    assert jobs == expected and len(jobs) == len(LB.CONTROLLERS) * len(LB.leaderboard_tasks()) * len(LB.SUITES)
    campaign = tmp_path / "campaign"
    small = LB.leaderboard_jobs(["zero"], ["straighten"], ["calm"], 1, "v2")
    run_campaign(small, campaign, plots=False, echo=lambda _m: None)
    results, docs, img = tmp_path / "results.json", tmp_path / "benchmarks.md", tmp_path / "img"
    assert LB.main(["--from-campaign", str(campaign), "--results", str(results), "--docs", str(docs),
                    "--img", str(img)]) == 0
    (summary,) = json.loads(results.read_text())["summaries"]
    assert (summary["controller"], summary["task"], summary["suite"], summary["episodes"]) == (
        "zero", "straighten", "calm", 1)
    assert "| zero | calm | 0% |" in docs.read_text() and (img / "leaderboard_straighten.png").is_file()


@pytest.mark.parametrize("version", ["v1", "v2", "v3"])
def test_the_pages_of_suites_v1_to_v3_render_from_their_results_files_as_published(version):
    """tests/benchmarks/golden/benchmarks_<v>.md: the page benchmarks/leaderboard.py renders from the results
    file, with the two parts that it does not read from the results (the LQR design, computed from the plant,
    and baselines/configs/pid.toml) marked."""
    summaries = json.loads((ROOT / "benchmarks" / "results" / f"leaderboard_{version}.json").read_text())["summaries"]
    plots = [f"leaderboard_{t}.png" for t in LEGACY.leaderboard_tasks()]  # the bar charts it always wrote
    page = LEGACY.render(summaries, plots=plots, lqr=LQR_MARK, version=version, pid_gains=PID_MARK)
    assert page == (GOLDEN / f"benchmarks_{version}.md").read_text()
    assert page == LB.render(summaries, plots=plots, lqr=LQR_MARK, version=version).replace(LB.pid_gains_text(),
                                                                                             PID_MARK)
