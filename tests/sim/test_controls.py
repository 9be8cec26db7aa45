"""heliman_env/sim/controls.py: control tables read as checked data (their encoding, CSV fields and numbers, a
probe-force table's forces), each bad one a ControlTableError naming the file, row and column."""

from __future__ import annotations

from pathlib import Path

import pytest

from heliman_env.cli import main
from heliman_env.errors import HeliManInputError
from heliman_env.sim.controls import ControlTable, ControlTableError
from tests.sim.test_scenario import load_error, scenario


def test_a_probe_force_table_beyond_ten_times_the_rsd_limit_is_refused(tmp_path: Path, capsys) -> None:
    (tmp_path / "f.csv").write_text("t,probe_fx,probe_fy\n0,0,0\n1,1e15,0\n")
    path = scenario(tmp_path, '[control]\ntype = "table"\ntable = "f.csv"\n')
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "column 'probe_fx': 1000000000000000.0 N at t = 1.0 s is beyond 250000 N" in err
    assert not (tmp_path / "out").exists()


def test_a_csv_field_over_the_field_limit_is_named(tmp_path: Path) -> None:
    path = tmp_path / "big.csv"
    path.write_text("t,rsd_vx,rsd_vy\n0,0,0\n1," + "1" * 200_000 + ",0\n")
    with pytest.raises(ControlTableError, match=r"big\.csv: row 3: not a CSV row: field larger than field limit"):
        ControlTable(path)
    path.write_text("t,rsd_vx,rsd_vy\n0,0,0\n1," + "1" * 100 + ",0\n")  # long but within the csv limit
    with pytest.raises(ControlTableError, match=r"row 3, column 'rsd_vx': '1111.*at most 64 characters"):
        ControlTable(path)


def test_non_utf8_files_are_named(tmp_path: Path) -> None:
    table = tmp_path / "latin1.csv"
    table.write_bytes("# d\xe9but\nt,rsd_vx,rsd_vy\n0,0,0\n".encode("latin-1"))
    with pytest.raises(ControlTableError, match=r"latin1\.csv: not UTF-8 text \(byte 3\)"):
        ControlTable(table)
    path = tmp_path / "s.toml"
    path.write_bytes('description = "caf\xe9"\n'.encode("latin-1"))
    assert "not UTF-8 text (byte 18" in load_error(path)


def test_a_byte_order_mark_is_allowed_and_a_nul_byte_named(tmp_path: Path) -> None:
    table = tmp_path / "bom.csv"
    table.write_bytes(b"\xef\xbb\xbft,rsd_vx,rsd_vy\n0,0.1,0\n")
    assert ControlTable(table).form == "rsd"  # as Excel writes it
    table.write_bytes(b"t,rsd_vx,rsd_vy\n0,0\x00,0\n")
    with pytest.raises(ControlTableError, match=r"row 2, column 'rsd_vx': '0\\x00' is not a number"):
        ControlTable(table)


def test_input_errors_of_the_simulator_are_the_projects_input_errors() -> None:
    assert issubclass(ControlTableError, HeliManInputError)
