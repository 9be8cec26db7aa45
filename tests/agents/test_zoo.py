"""agents/zoo.py: an rl-zoo3 run folder's settings files are read as plain, bounded data (no Python tags, no
aliases that expand without bound, no oversized files), its model zip's entries bounded before they are
inflated."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from agents.checkpoint import MAX_FILE_BYTES, PolicyFileError
from agents.zoo import MAX_YAML_BYTES, read_entry, read_zoo_yaml


@pytest.mark.parametrize(("text", "message"), [
    ('a: &a ["x", "x", "x"]\nb: [*a, *a, *a]\n', "aliases are not read"),
    ("a: !!python/object/apply:os.system ['true']\n", "not an rl-zoo3 yaml file of plain data"),
    ("a: " + "9" * 5000 + "\n", "not an rl-zoo3 yaml file of plain data"),
    ("x" * (MAX_YAML_BYTES + 1), "an rl-zoo3 settings file is at most"),
], ids=["alias", "python-tag", "huge-integer", "size"])  # fmt: skip
def test_a_settings_file_that_is_not_plain_bounded_data_is_refused(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "config.yml"
    path.write_text(text)
    with pytest.raises(PolicyFileError, match=message) as err:
        read_zoo_yaml(path)
    assert str(path) in str(err.value)


def test_a_zip_entry_that_inflates_beyond_its_bound_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "model.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("data", b" " * (MAX_FILE_BYTES + 1))
    with zipfile.ZipFile(path) as zf, pytest.raises(PolicyFileError, match="bytes uncompressed: at most"):
        read_entry(zf, "data", path)
