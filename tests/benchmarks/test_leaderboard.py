"""The leaderboard (benchmarks/leaderboard.py): the page of suite v4 (docs/templates/benchmarks_v4.md, ranked by
safe success, with its per-episode results and pictures), the learned agents it takes from agents/pretrained,
its campaign file, and the pages of suites v1-v3 (benchmarks/leaderboard_legacy.py) as they were published."""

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
LEGACY = LB.legacy
GOLDEN = ROOT / "tests" / "benchmarks" / "golden"
LQR_MARK, PID_MARK = "LQR REPORT (baselines.lqr)", "PID GAINS (baselines/configs/pid.toml)"
"""What the golden pages hold in place of the two parts that are not read from the results file."""


def fake(ctrl: str, task: str, suite: str, **values: Any) -> dict[str, Any]:
    """A summary with every key the pages read; 10 episodes, all successful unless values say otherwise."""
    s = {
        "controller": ctrl, "task": task, "suite": suite, "episodes": 10, "success_rate": 1.0, "failures": {},
        "mean_time_s": 40.0, "p95_time_s": 50.0, "peak_probe_force_kN": 5.0, "peak_probe_force_pct": 20.0,
        "force_limit_episodes": 0, "peak_side_force_ratio": 0.1, "mean_sliding_time_s": 0.0,
        "travel_limit_hits": 0, "lock_side_load_exceedances": 0, "min_clearance_m": 0.5,
        "mean_control_effort": 20.0, "cost": 0.0, "rsd_force_limit_kN": 25.0, "wall_time_s": 5.0,
        "safe_success_rate": 1.0, "force_budget_kN": 15.0, "mean_peak_probe_force_kN": 4.0, "mean_excess_kN": 1.0,
        "max_excess_kN": 2.0, "cost_budget_s": 1.0,
    }  # fmt: skip
    s.update(values)
    return s


# ---- the pages of suites v1-v3 ------------------------------------------------------------------------------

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


def legacy_render(**kw: Any) -> str:
    return LEGACY.render(SUMMARIES, plots=["leaderboard_straighten.png"], lqr="LQR POLES TABLE", version="v9", **kw)


def test_every_placeholder_of_the_earlier_page_is_filled_from_the_summaries():
    template = LB.read_template(LEGACY.TEMPLATE)
    values = LEGACY.page_values(SUMMARIES, plots=[], lqr="", version="v9")
    assert LB.placeholders(template) == set(values)  # no placeholder without a value, no value unused
    page = legacy_render()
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
        legacy_render(template=bad)
    with pytest.raises(LB.TemplateError, match=r"benchmarks\.md: no value for placeholder\(s\) \$not_computed, "
                                               r"\$targets_table$"):  # the v4 page has no targets table
        LB.render([fake("pid", "traverse", "calm")], plots=[], lqr="", version="v4", template=bad)


@pytest.mark.parametrize("version", ["v1", "v2", "v3"])
def test_the_pages_of_suites_v1_to_v3_render_from_their_results_files_as_published(version):
    """tests/benchmarks/golden/benchmarks_<v>.md: the page benchmarks/leaderboard.py rendered from the results
    file before suite v4, with the two parts that it does not read from the results (the LQR design, computed
    from the plant, and baselines/configs/pid.toml) marked."""
    summaries = LB.read_results(ROOT / "benchmarks" / "results" / f"leaderboard_{version}.json")
    plots = [f"leaderboard_{t}.png" for t in LEGACY.leaderboard_tasks()]  # the bar charts it always wrote
    page = LB.render(summaries, plots=plots, lqr=LQR_MARK, version=version, pid_gains=PID_MARK)
    assert page == (GOLDEN / f"benchmarks_{version}.md").read_text()


def test_the_v2_page_command_writes_the_published_page_beside_the_current_one(tmp_path, monkeypatch):
    monkeypatch.setattr(LB, "lqr_report", lambda: LQR_MARK)
    img = tmp_path / "img"
    assert LB.default_docs("v2") == ROOT / "docs" / "benchmarks_v2.md"  # docs/benchmarks.md is suite v4's
    assert LB.default_docs(LB.VERSION) == ROOT / "docs" / "benchmarks.md"
    assert LB.main(["--version", "v2", "--from-json", "--docs", str(tmp_path / "page.md"), "--img", str(img)]) == 0
    golden = (GOLDEN / "benchmarks_v2.md").read_text().replace(PID_MARK, LB.pid_gains_text())
    assert (tmp_path / "page.md").read_text() == golden
    assert sorted(p.name for p in img.iterdir()) == sorted(f"leaderboard_{t}.png" for t in LEGACY.leaderboard_tasks())


# ---- the page of suite v4 -----------------------------------------------------------------------------------


def test_rows_are_ranked_by_safe_success_then_by_the_mean_peak_within_each_condition():
    summaries = [
        fake("pid", "traverse", "calm", safe_success_rate=0.9, mean_peak_probe_force_kN=9.0),
        fake("lqr", "traverse", "calm", safe_success_rate=1.0, mean_peak_probe_force_kN=12.0),
        fake("mpc", "traverse", "calm", safe_success_rate=0.9, mean_peak_probe_force_kN=7.0),
        fake("zero", "traverse", "calm", safe_success_rate=0.0, success_rate=0.0, mean_peak_probe_force_kN=0.0),
        fake("ppo:pretrained/traverse-ppo", "traverse", "calm", safe_success_rate=0.9, mean_peak_probe_force_kN=7.0),
        fake("pid", "traverse", "windy", safe_success_rate=0.5, mean_peak_probe_force_kN=14.0),
        fake("zero", "traverse", "windy", safe_success_rate=0.5, mean_peak_probe_force_kN=3.0),
        fake("pid", "stow", "calm"),
    ]
    ranked = {cond: [s["controller"] for s in runs] for cond, runs in LB.ranked(summaries, "traverse", "v4")}
    # equal safe success and mean peak: the page's controller order (the registered ones before the agents)
    assert ranked == {"calm": ["lqr", "mpc", "ppo:pretrained/traverse-ppo", "pid", "zero"], "windy": ["zero", "pid"]}
    rows = [line for line in LB.table(summaries, "traverse", "v4").splitlines()[2:]]
    assert [r.split(" | ")[:3] for r in rows] == [
        ["| calm", "1", "lqr"], ["| calm", "2", "mpc"], ["| calm", "3", "ppo:pretrained/traverse-ppo"],
        ["| calm", "4", "pid"], ["| calm", "5", "zero"], ["| windy", "1", "zero"], ["| windy", "2", "pid"]]  # fmt: skip
    assert rows[0] == "| calm | 1 | lqr | 100% | 100% | 5.0 | 12.0 | +1.0 | +2.0 | 40.0 | - |"
    assert "| traverse | calm | lqr (100%, 12.0 kN) | mpc (90%, 7.0 kN) | ppo:pretrained/traverse-ppo (90%, " \
           "7.0 kN) |" in LB.ranking_table(summaries, "v4")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A tiny v4 campaign (zero and pid on straighten, calm and windy, two scenarios each) and the page made
    from it by --from-campaign."""
    from heliman_env.bench.campaign import run_campaign

    root = tmp_path_factory.mktemp("leaderboard")
    campaign = root / "campaign"
    jobs = LB.leaderboard_jobs(["zero", "pid"], ["straighten"], ["calm", "windy"], 2, "v4")
    run_campaign(jobs, campaign, plots=False, echo=lambda _m: None)
    out = {"campaign": campaign, "results": root / "results.json", "docs": root / "benchmarks.md", "img": root / "img"}
    mp = pytest.MonkeyPatch()
    mp.setattr(LB, "lqr_report", lambda: LQR_MARK)
    try:
        assert LB.main(["--from-campaign", str(campaign), "--results", str(out["results"]), "--docs",
                        str(out["docs"]), "--img", str(out["img"])]) == 0
    finally:
        mp.undo()
    return out


def test_the_v4_page_from_a_tiny_campaign_ranks_by_safe_success_and_has_its_picture(tiny):
    page = tiny["docs"].read_text()
    assert "$" not in page and not re.search(r"\{\w+\}", page) and page.startswith("# Benchmarks")
    summaries = LB.read_results(tiny["results"])
    values = LB.page_values(summaries, plots=[], lqr="", version="v4")
    assert LB.placeholders(LB.read_template(LB.TEMPLATE)) == set(values)  # each filled, none computed unused
    assert {(s["controller"], s["suite"]) for s in summaries} == {(c, s) for c in ("zero", "pid")
                                                                  for s in ("calm", "windy")}
    assert LB.table(summaries, "straighten", "v4") in page and "### traverse" not in page
    header = ("| condition | rank | controller | safe success | success | peak (kN) | mean peak (kN) | "
              "mean excess (kN) | largest excess (kN) | mean time (s) | failures |")
    assert header in page
    for cond, runs in LB.ranked(summaries, "straighten", "v4"):
        assert [LB.rank_key(s) for s in runs] == sorted(LB.rank_key(s) for s in runs)
        for k, s in enumerate(runs):
            row = (f"| {cond} | {k + 1} | {s['controller']} | {s['safe_success_rate']:.0%} | {s['success_rate']:.0%} | "
                   f"{s['peak_probe_force_kN']:.1f} | {s['mean_peak_probe_force_kN']:.1f} |")
            assert row in page, row
    zero_calm = LB.find_summary(summaries, "zero", "straighten", "calm")
    assert zero_calm["safe_success_rate"] == 0.0 and "timeout 2" in page
    # the picture, referenced from the page
    picture = tiny["img"] / "leaderboard_straighten_v4.png"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 20_000
    assert "](img/leaderboard_straighten_v4.png)" in page
    # the force budget and its margin, computed; the conditions from the conditions file
    assert "force budget**\nof 15 kN (60 % of the 25 kN RSD force limit" in page
    assert "leaves 10 kN, 40 % of the limit" in page
    from heliman_env.bench.suite import load_suite

    for cond in LB.suite_conditions("v4"):
        assert f": {load_suite('straighten', cond, 'v4').description}" in page, cond


def test_the_v4_results_keep_the_episodes_and_the_page_regenerates_from_them(tiny, tmp_path, monkeypatch):
    data = json.loads(tiny["results"].read_text())
    assert data["version"] == "v4"
    for column in ("episode", "seed", "success", "safe_success", "peak_probe_force_kN", "floor_kN", "excess_kN",
                   "time_s"):
        assert column in data["episode_columns"], column
    summaries = LB.read_results(tiny["results"])
    for s in summaries:
        rows = s["episode_rows"]
        assert [r["episode"] for r in rows] == [0, 1] and len({r["seed"] for r in rows}) == 2
        # the summary's scores are those of its rows
        assert s["safe_success_rate"] == sum(r["safe_success"] for r in rows) / len(rows)
        assert s["peak_probe_force_kN"] == pytest.approx(max(r["peak_probe_force_kN"] for r in rows), rel=1e-5)
        assert s["mean_excess_kN"] == pytest.approx(sum(r["excess_kN"] for r in rows) / len(rows), rel=1e-4, abs=1e-4)
        for r in rows:
            assert r["excess_kN"] == pytest.approx(r["peak_probe_force_kN"] - r["floor_kN"], abs=2e-4)
            assert r["safe_success"] == (r["success"] and r["peak_probe_force_kN"] <= s["force_budget_kN"]
                                         and r["episode_cost_s"] <= s["cost_budget_s"])
    # the floor statistics: one floor per scenario, the same under every controller
    cells = {(c["task"], c["suite"]): c for c in LB.floor_cells(summaries, "v4")}
    for cond in ("calm", "windy"):
        floors = {(r["seed"], r["floor_kN"]) for s in summaries if s["suite"] == cond for r in s["episode_rows"]}
        assert len(floors) == 2  # two scenarios, each with one floor whatever the controller
        assert cells["straighten", cond]["under"] == sum(f <= 15.0 for _, f in floors)
        assert f"| straighten | {cond} | 2 | {cells['straighten', cond]['under']} (" in tiny["docs"].read_text()
    # --from-json gives the same page
    monkeypatch.setattr(LB, "lqr_report", lambda: LQR_MARK)
    again = tmp_path / "again.md"
    assert LB.main(["--from-json", "--results", str(tiny["results"]), "--docs", str(again), "--img",
                    str(tmp_path / "img")]) == 0
    assert again.read_text() == tiny["docs"].read_text()
    assert LB.read_results(tiny["results"]) == summaries and LB.results_text("v4", summaries) == \
        tiny["results"].read_text()


# ---- the learned agents and the campaign file --------------------------------------------------------------


def _agent(folder, name: str, env_id: str | None) -> None:
    (folder / name).mkdir(parents=True)
    if env_id is not None:
        (folder / name / "manifest.json").write_text(json.dumps({"format": "heliman-policy/1", "env_id": env_id}))


def test_the_learned_agents_are_the_shipped_policies_of_the_suites_task_version(tmp_path, capsys):
    folder = tmp_path / "pretrained"
    _agent(folder, "traverse-new", "HeliMan/Traverse-v2")
    _agent(folder, "stow-new", "HeliMan/Stow-v2")
    _agent(folder, "traverse-old", "HeliMan/Traverse-v1")
    _agent(folder, "unknown", "HeliMan/Fly-v2")
    _agent(folder, "empty", None)
    agents = LB.learned_agents("v4", folder)
    assert [(a.name, a.task, a.controller) for a in agents] == [
        ("stow-new", "stow", f"ppo:{folder / 'stow-new'}"),
        ("traverse-new", "traverse", f"ppo:{folder / 'traverse-new'}")]
    notes = capsys.readouterr().out.splitlines()
    assert len(notes) == 3 and all(n.startswith("leaderboard: skipping ppo:") for n in notes)
    old = next(n for n in notes if "traverse-old" in n)
    assert "trained on HeliMan/Traverse-v1 (task version 1); suite v4 scores the tasks of version 2" in old
    assert "HeliMan/Fly-v2, which this release does not register" in next(n for n in notes if "unknown" in n)
    assert "no readable manifest.json" in next(n for n in notes if "empty" in n)
    # each agent runs on its own task only, under every condition
    jobs = LB.leaderboard_jobs(["zero"], ["traverse"], ["calm", "windy"], 1, "v4", agents)
    assert [(j.controller, j.task, j.suite) for j in jobs] == [
        ("zero", "traverse", "calm"), ("zero", "traverse", "windy"),
        (agents[1].controller, "traverse", "calm"), (agents[1].controller, "traverse", "windy")]
    # the suites of the earlier layout have no learned agents
    assert LB.learned_agents("v2", folder) == []
    # a shipped policy's folder as the results file records it: its repository path, from any machine
    settings = {"run": "/cluster/node7/heliman/agents/pretrained/traverse-ppo", "out": f"{ROOT}/runs/a", "k": [1]}
    assert LB.portable({"controller_settings": settings}) == {
        "controller_settings": {"run": "agents/pretrained/traverse-ppo", "out": "runs/a", "k": [1]}}


def test_the_shipped_policies_are_each_taken_on_their_task_or_skipped_with_a_note():
    notes: list[str] = []
    agents = LB.learned_agents("v4", note=notes.append)
    shipped = sorted(d.name for d in LB.PRETRAINED.iterdir() if d.is_dir())
    assert sorted([a.name for a in agents] + [n.split("ppo:pretrained/")[1].split(":")[0] for n in notes]) == shipped
    for a in agents:
        assert a.controller == f"ppo:pretrained/{a.name}" and a.task in LB.suite_tasks("v4")
        assert LB.TASKS[a.env_id].version == 2
    for n in notes:
        assert n.startswith("leaderboard: skipping ppo:pretrained/") and "suite v4 scores the tasks of version 2" in n


def test_the_campaign_files_are_the_leaderboards_job_lists():
    """benchmarks/campaigns/leaderboard.toml is the v4 leaderboard (written by --write-campaign: write it again
    when the shipped agents change), leaderboard_v2.toml the v2 one."""
    from heliman_env.bench.campaign import load_campaign
    from heliman_env.bench.suite import conditions, tasks

    path = ROOT / "benchmarks" / "campaigns" / "leaderboard.toml"
    jobs, _ = load_campaign(path)
    agents = LB.learned_agents("v4", note=lambda _m: None)
    hint = "run: python benchmarks/leaderboard.py --write-campaign benchmarks/campaigns/leaderboard.toml"
    assert jobs == LB.default_jobs("v4", note=lambda _m: None), hint
    assert path.read_text() == LB.campaign_toml("v4", note=lambda _m: None), hint
    assert len(jobs) == (len(LB.CONTROLLERS) * len(tasks("v4")) + len(agents)) * len(conditions("v4"))
    assert all(j.version == "v4" and j.episodes is None for j in jobs)
    jobs_v2, _ = load_campaign(ROOT / "benchmarks" / "campaigns" / "leaderboard_v2.toml")
    assert jobs_v2 == LB.default_jobs("v2")
    assert len(jobs_v2) == len(LEGACY.CONTROLLERS) * len(tasks("v2")) * len(conditions("v2"))
