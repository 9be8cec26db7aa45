"""Property: any control table file, however mangled (columns, values, separators, comments, encodings),
either loads into a table whose commands are finite at any time, or raises ControlTableError naming the
file. Never another exception type."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from heliman_env.sim.controls import FORMS, OPTIONAL_BUTTONS, ControlTable, ControlTableError
from tests.fuzz.strategies import fuzz_settings

NAMES = ["t", *(c for cont, buttons in FORMS.values() for c in (*cont, *buttons)), *OPTIONAL_BUTTONS, "speed", "",
         " t", "T", "t,t"]
CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-10.0, max_value=100.0).map(lambda v: f"{v:g}"),
    st.integers(-5, 200).map(str),
    st.sampled_from(["", " ", "nan", "inf", "-inf", "1e999", "1_000", "0x10", "fast", "1,5", '"1"', "\x00", "é",
                     "1" * 70, "#", "\t2"]),
)


@st.composite
def tables(draw: st.DrawFn) -> bytes:
    """A header of plausible and bad column names, then rows: mostly times increasing, values of every kind."""
    form = draw(st.sampled_from(sorted(FORMS)))
    cont, buttons = FORMS[form]
    header = ["t", *cont, *draw(st.lists(st.sampled_from([*buttons, *OPTIONAL_BUTTONS]), unique=True, max_size=2))]
    clean = draw(st.integers(0, 2)) == 0  # a third are well formed (then commands are checked), the rest mangled
    if not clean and draw(st.booleans()):
        header = draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=6))
    lines = [",".join(header)]
    t = 0.0
    for _ in range(draw(st.integers(1 if clean else 0, 8))):
        t += draw(st.sampled_from([0.1, 1.0, 2.5])) if clean else draw(st.sampled_from([0.1, 1.0, 0.0, -0.5, 2.5]))
        if clean:
            cells = [repr(t), *(repr(draw(st.floats(-3e4, 3e4))) for _ in header[1:])]
        else:
            cells = [repr(t) if draw(st.booleans()) else draw(CELLS)]
            cells += [draw(CELLS) if draw(st.integers(0, 4)) == 0 else repr(draw(st.floats(-1.0, 1.0)))
                      for _ in range(len(header) - 1 + draw(st.sampled_from([0, 0, 0, 1, -1])))]
        lines.append(",".join(cells))
        if draw(st.integers(0, 6)) == 0:
            lines.append(draw(st.sampled_from(["# a comment", "", "  "] if clean else [",,,", '"unclosed', "#x"])))
    text = "\n".join(lines) + "\n"
    encoding = draw(st.sampled_from(["utf-8", "utf-8-sig"] if clean else ["utf-8", "utf-8", "latin-1", "utf-16"]))
    try:
        return text.encode(encoding)
    except UnicodeEncodeError:
        return text.encode("utf-8")


@fuzz_settings(300)
@given(tables(), st.lists(st.floats(-5.0, 50.0), min_size=1, max_size=4))
def test_control_tables(tmp_path_factory: pytest.TempPathFactory, raw: bytes, times: list[float]) -> None:
    path = tmp_path_factory.mktemp("table") / "table.csv"
    path.write_bytes(raw)
    try:
        table = ControlTable(path)
    except ControlTableError as exc:
        assert str(path) in str(exc), str(exc)
        event("refused")
        return
    event("accepted")
    for t in times:
        cmd = table.command(t, (0.25, 0.1))
        assert all(math.isfinite(v) for v in (cmd.vx, cmd.vy, cmd.fx, cmd.fy))
        assert abs(cmd.vx) <= 0.25 + 1e-12 or table.form != "joystick"


@fuzz_settings(50)
@given(st.binary(max_size=400))
def test_control_tables_of_any_bytes(tmp_path_factory: pytest.TempPathFactory, raw: bytes) -> None:
    path = tmp_path_factory.mktemp("table") / "raw.csv"
    path.write_bytes(raw)
    try:
        ControlTable(path)
    except ControlTableError as exc:
        assert str(path) in str(exc)


def test_a_missing_table_and_a_folder(tmp_path: Path) -> None:
    with pytest.raises(ControlTableError, match="does not exist"):
        ControlTable(tmp_path / "none.csv")
    with pytest.raises(ControlTableError, match="does not exist"):
        ControlTable(tmp_path)
