"""The paper's six validation cases and the verification table (`heliman validate`, docs/validation.md).

Each shipped case must do what the paper says it does (checks evaluated on its full run), the hand
calculations must agree with the model, the committed tables must be what their generator writes, and
`heliman validate --short` must run end to end (the CI smoke run).
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from heliman_env.cli import main
from heliman_env.model import load_aircraft, load_deck
from heliman_env.sim import validation as V
from heliman_env.sim.scenario import load_scenario
from heliman_env.sim.validation import hand as H
from heliman_env.sim.validation.verification import verification_rows
from tests import ROOT

GENERATOR = ROOT / "benchmarks" / "make_validation_cases.py"


@pytest.fixture(scope="module")
def results() -> dict[int, V.CaseResult]:
    return {n: V.run_case(n) for n in V.CASES}


@pytest.mark.parametrize("n", V.CASES)
def test_case_does_what_the_paper_describes(results: dict[int, V.CaseResult], n: int) -> None:
    r = results[n]
    assert r.checks, "every case has checks"
    failed = [f"{c.text}: {c.value}" for c in r.checks if not c.passed]
    assert not failed, failed


def test_headline_numbers(results: dict[int, V.CaseResult]) -> None:
    """The figures quoted in docs/validation.md, with margins wide enough for the numerics, tight enough to
    catch a case that stops doing its manoeuvre."""
    s = {n: r.summary for n, r in results.items()}
    assert 10.0 < s[1]["peak_probe_force_kN"] < 25.0 and abs(s[1]["final_heading_deg"] + 13.0) < 0.1
    assert abs(s[2]["final_heading_deg"] + 13.0) < 0.1
    assert 87.0 < s[3]["final_heading_deg"] < 93.0 and abs(abs(s[3]["final_castor_deg"]) - 90.0) < 5.0
    assert s[4]["initial_heading_deg"] == pytest.approx(90.0) and abs(s[4]["final_heading_deg"]) < 5.0
    assert abs(abs(s[5]["final_castor_deg"]) - 180.0) < 1.0
    assert s[6]["final_x_m"] - results[6].history["x"][0] == pytest.approx(7.5, abs=0.1)
    for n in V.CASES:
        assert s[n]["force_limited_rows"] == 0 and s[n]["peak_probe_force_kN"] < 25.0


def test_case1_float_dissipates_and_tires_balance(results: dict[int, V.CaseResult]) -> None:
    h = results[1].history
    k = lambda t: int(np.argmin(np.abs(h["t"] - t)))  # noqa: E731
    assert abs(h["probe_fy_h"][k(59.9)]) > 5e3 and abs(h["probe_fy_h"][k(63.0)]) < 50.0
    # After the float, the main deflections are equal and opposite (the balance of Fig 23).
    assert h["main_left_dy"][-1] == pytest.approx(-h["main_right_dy"][-1], abs=5e-5)
    # Eq 42 leaves the y force alone (paper: "no effect on the y component") and raises the x force.
    ax = results[1].extras["axle"]
    assert np.max(np.abs(ax["probe_fy_h"] - h["probe_fy_h"])) < 0.01 * np.max(np.abs(h["probe_fy_h"]))
    assert np.sum(np.abs(ax["probe_fx_h"])) > np.sum(np.abs(h["probe_fx_h"]))


def test_every_check_says_what_it_tests(results: dict[int, V.CaseResult]) -> None:
    """Checks are labelled behaviour, hand, consistency or input; the ones that cannot fail on a wrong model
    (the float law, the scripted claw motion) are not labelled behaviour."""
    from heliman_env.sim.validation.cases import KINDS

    kinds = {c.text: c.kind for r in results.values() for c in r.checks}
    assert set(kinds.values()) <= set(KINDS) and set(kinds.values()) == set(KINDS)
    for text, kind in kinds.items():
        if "float law" in text or "float at" in text:
            assert kind == "consistency", text
        if "RSD limits" in text or "scripted" in text or "quarter circle" in text:
            assert kind == "input", text
    assert sum(k == "behaviour" for k in kinds.values()) >= 12


def test_the_case6_relaxation_check_can_fail(results: dict[int, V.CaseResult]) -> None:
    """The check of Eq 27 in case 6 measures a relaxation length: it fails on a history whose antisymmetric
    main deflection relaxes over a wrong length (0.30 m, or the paper's L_y taken for L_u) or with time
    instead of distance."""
    from heliman_env.sim.validation.checks import CASE6_TOW_START, case_checks, main_relaxation

    h = results[6].history
    rolled, delta = main_relaxation(h)
    common = 0.5 * (h["main_left_dy"] + h["main_right_dy"])
    start = int(np.argmin(np.abs(h["t"] - CASE6_TOW_START)))
    after = h["t"] > CASE6_TOW_START
    lu = 0.3728
    for fake_delta in (delta[start] * np.exp(-rolled / 0.30), delta[start] * np.exp(-rolled / 0.5),
                       delta[start] * np.exp(-(h["t"] - CASE6_TOW_START) * 0.25 / (2 * lu))):
        fake = dict(h)
        d = np.where(after, fake_delta, delta)
        fake["main_left_dy"], fake["main_right_dy"] = common + d, common - d
        relax = [c for c in case_checks(6, fake, {}) if "antisymmetric" in c.text]
        assert len(relax) == 1 and not relax[0].passed, relax[0].value
    assert next(c for c in case_checks(6, h, {}) if "antisymmetric" in c.text).passed


def test_the_case3_attribution_check_can_fail(results: dict[int, V.CaseResult]) -> None:
    """The case 3 peak is attributed from the force balance: had the castor carried it (its joint reaction
    swapped with the main tires' side forces) the check would fail."""
    from heliman_env.sim.validation.checks import case_checks

    h = dict(results[3].history)
    k = int(np.argmax(np.hypot(h["probe_fx"], h["probe_fy"])))
    mains = h["main_left_fy"][k] + h["main_right_fy"][k]
    fake = {key: value.copy() for key, value in h.items()}
    fake["joint_fy"][k], fake["main_left_fy"][k], fake["main_right_fy"][k] = mains, 0.5 * h["joint_fy"][k], \
        0.5 * h["joint_fy"][k]
    peak = next(c for c in case_checks(3, fake, {}) if "peak probe force" in c.text)
    assert not peak.passed, peak.value


def test_verification_table_agrees() -> None:
    rows = verification_rows()
    assert len(rows) >= 15
    bad = [(v.quantity, v.hand, v.model, v.error) for v in rows if not v.passed]
    assert not bad, bad


def test_hand_calculations_are_the_documented_numbers() -> None:
    """The hand formulas reproduce docs/model.md's figures for the default aircraft (so a wrong hand
    formula cannot agree with a wrong model by accident)."""
    a, d = load_aircraft(), load_deck()
    loads = H.hand_static_loads(a, d.gravity)
    assert sum(loads.values()) == pytest.approx(9000.0 * 9.81)
    assert loads["main_left"] == pytest.approx(30_780.0, abs=1.0) and loads["tail_left"] == pytest.approx(
        13_365.0, abs=1.0)
    main = H.hand_tire_of_type(loads["main_left"], 0.254, 0.33, 0.93e6, 0.93e6, "VII")
    assert main.dz == pytest.approx(0.0384, abs=1e-4) and main.k == pytest.approx(530e3, rel=1e-3)
    assert main.lu == pytest.approx(0.373, abs=1e-3) and main.ly == pytest.approx(0.316, abs=1e-3)
    assert main.n == pytest.approx(250e3, rel=2e-3)
    assert H.hand_aircraft_tow_force(a, d, 0.25) == pytest.approx(0.025 * 88290 + 0.5 * 1.225 * 0.0625 * 6.0)
    assert H.hand_probe_force(0.015, 5e4, 0.01, 2e6) == pytest.approx(500 + 0.005 * 2e6)
    assert H.hand_ellipse(2.0, 1.0, 0.0) == pytest.approx(2.0) and H.hand_ellipse(2.0, 1.0, math.pi / 2) == 1.0


def test_shipped_cases_are_table_driven_and_match_their_generator(tmp_path: Path) -> None:
    folder = V.validation_folder()
    names = [f"case{n}" for n in V.CASES] + [f"case2_{v}" for v in V.CASE2_VARIANTS]
    for name in names:
        sc = load_scenario(folder / f"{name}.toml")
        assert sc.control.type == "table" and sc.control.table == f"{name}.csv"
        assert (folder / f"{name}.csv").is_file()
    spec = importlib.util.spec_from_file_location("make_validation_cases", GENERATOR)
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    gen.main(tmp_path)
    for name in names:
        assert (tmp_path / f"{name}.csv").read_text() == (folder / f"{name}.csv").read_text(), name
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"{name}.csv" for name in names)


def test_case2_variants_differ_from_case2_only_in_float_and_the_claw_path() -> None:
    """case2_held and case2_misaligned: the same aircraft, initial state and tow as case 2, float off, the
    claw steered at 13 deg (along the heading) and 12 deg to starboard (by the table's lateral speed)."""
    base = V.load_case(2)
    for variant, angle in (("held", 13.0), ("misaligned", 12.0)):
        sc = V.load_variant(f"case2_{variant}")
        assert sc.initial == base.initial and sc.aircraft == base.aircraft and sc.deck == base.deck
        lines = (V.validation_folder() / f"case2_{variant}.csv").read_text().splitlines()
        table = np.genfromtxt([line for line in lines if not line.startswith("#")], delimiter=",", names=True)
        assert not table["float"].any()
        tow = table["rsd_vx"] != 0.0
        np.testing.assert_allclose(-table["rsd_vy"][tow] / table["rsd_vx"][tow], math.tan(math.radians(angle)),
                                   rtol=1e-5)


def test_case_setups_follow_the_paper() -> None:
    c1 = V.load_case(1)
    assert math.degrees(c1.initial.heading) == pytest.approx(-13.0) and c1.initial.castor_mode == 1
    probe_y = c1.initial.y + 0.10 * math.sin(c1.initial.heading)
    assert probe_y == pytest.approx(-0.102, abs=1e-5)  # the claw, holding the probe, 10.2 cm to starboard
    assert V.load_case(2).initial.castor_mode == 1 and V.load_case(3).initial.castor_mode == 0
    assert math.degrees(V.load_case(4).initial.heading) == pytest.approx(90.0)
    assert V.load_case(5).initial.castor_mode == 0
    c6 = V.load_case(6)
    assert c6.initial.tail_probe and any(abs(d) > 0 for d in c6.initial.tire_deflections)


def test_validate_short_runs_all_six_cases(tmp_path: Path) -> None:
    out, docs = tmp_path / "val", tmp_path / "docs"
    docs.mkdir()
    assert main(["validate", "--short", "--out", str(out), "--docs", str(docs)]) == 0
    for n in V.CASES:
        sub = out / f"case{n}"
        h = np.genfromtxt(sub / "history.csv", delimiter=",", names=True)
        full = V.load_case(n).duration
        assert h["t"][-1] == pytest.approx(V.SHORT_FRACTION * full, abs=0.06)
        assert (sub / f"case{n}.png").read_bytes()[:4] == b"\x89PNG"
        assert json.loads((sub / "meta.json").read_text())["case"] == n
    summary = json.loads((out / "summary.json").read_text())
    assert summary["short"] is True and all(v["passed"] for v in summary["verification"])
    assert list(docs.iterdir()) == [], "--short does not write the docs"
    assert main(["validate", "--short", "--out", str(out)]) == 2, "an existing output folder needs --force"


def tree(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file under folder: relative path -> (size, mtime in ns)."""
    return {str(f.relative_to(folder)): (f.stat().st_size, f.stat().st_mtime_ns)
            for f in sorted(folder.rglob("*")) if f.is_file()}


@pytest.mark.parametrize("short", [True, False], ids=["short", "full"])
def test_validate_writes_nothing_outside_out(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                             short: bool) -> None:
    """Without --docs only --out is written: not the checkout's docs/ (validation.md, img/validation), not
    the working folder."""
    before = tree(ROOT / "docs")
    cwd, out = tmp_path / "cwd", tmp_path / "out" / "val"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    assert main(["validate", *(["--short"] if short else []), "--out", str(out)]) == 0
    assert tree(ROOT / "docs") == before
    assert list(cwd.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cwd", "out"]
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["val"]
    assert not list(out.rglob("validation.md")) and not list(out.rglob("img"))
    assert sorted(p.name for p in out.iterdir()) == [*(f"case{n}" for n in V.CASES), "summary.json"]
    if not short:  # the checks' and verification rows' "passed" are JSON booleans, not "True" / "False"
        summary = json.loads((out / "summary.json").read_text())
        flags = [c["passed"] for case in summary["cases"].values() for c in case["checks"]]
        flags += [v["passed"] for v in summary["verification"]]
        assert flags and all(f is True or f is False for f in flags), flags


def test_validate_docs_writes_the_page_and_its_figures(tmp_path: Path) -> None:
    """--docs DIR renders every template (no placeholder left) and copies the figures next to the page."""
    out, docs = tmp_path / "val", tmp_path / "docs"
    assert main(["validate", "--out", str(out), "--docs", str(docs)]) == 0
    text = (docs / "validation.md").read_text()
    for n in V.CASES:
        assert f"### {V.TITLES[n]}" in text and f"![case {n}](img/validation/case{n}.png)" in text
        assert (docs / "img" / "validation" / f"case{n}.png").read_bytes() == (out / f"case{n}" /
                                                                              f"case{n}.png").read_bytes()
    assert (docs / "img" / "validation" / "case1_balance.png").is_file()
    assert (docs / "img" / "validation" / "case2_runs.png").is_file()
    # the page says what it is: verification, behaviour by kind, and no comparison with experiment
    for heading in ("(a) Verification", "(b) Behaviour the paper describes", "(c) No comparison with experiment",
                    "## (a) Verification: hand calculations against the model", "## (b) The paper's six cases"):
        assert heading in text, heading
    assert "{" not in text and "}" not in text and "**FAIL**" not in text
    assert "DESIGN" not in text and "/shared" not in text
    assert sorted(p.name for p in docs.iterdir()) == ["img", "validation.md"]


def test_validate_docs_without_templates_is_a_one_line_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    """An installed package has no docs/templates/validation: --docs fails at once, naming the folder, and
    writes nothing; without --docs the runs still work."""
    from heliman_env.sim.validation import report

    missing = tmp_path / "no-templates"
    monkeypatch.setattr(report, "TEMPLATE_DIR", missing)
    out, docs = tmp_path / "val", tmp_path / "docs"
    for short in ([], ["--short"]):
        assert main(["validate", *short, "--out", str(out), "--docs", str(docs)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("heliman validate: error: ") and str(missing) in err
        assert not out.exists() and not docs.exists()
    assert main(["validate", "--short", "--out", str(out)]) == 0
    assert (out / "summary.json").is_file() and not docs.exists()


def test_committed_validation_doc_exists() -> None:
    doc = ROOT / "docs" / "validation.md"
    text = doc.read_text()
    for n in V.CASES:
        assert f"### {V.TITLES[n]}" in text
        assert (ROOT / "docs" / "img" / "validation" / f"case{n}.png").is_file()
    assert "## (a) Verification" in text and "**FAIL**" not in text
    assert "no measured data" in text
