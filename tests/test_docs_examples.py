"""The Python examples of docs/examples.md run as they are written."""

from __future__ import annotations

import re

import pytest

from tests import ROOT

BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "examples.md").read_text(), flags=re.S)


def test_the_page_has_examples() -> None:
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_example_runs(k: int, capsys) -> None:
    exec(compile(BLOCKS[k], f"docs/examples.md block {k}", "exec"), {"__name__": f"example_{k}"})
    assert capsys.readouterr().out.strip()  # each example prints what it shows
