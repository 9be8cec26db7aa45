"""The documentation site's strict build can fail: .ci/run's mkdocs command, run on a tiny site with one
broken link, exits non-zero (a quiet `-q` build counts no warning and exits 0), and the real site builds
under it with no warning."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tests import ROOT

pytest.importorskip("mkdocs", reason="mkdocs is not installed (extra [docs])")


def _ci_mkdocs_command(site: Path) -> list[str]:
    """The mkdocs command line of .ci/run, with its output folder set to `site`."""
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
             if re.match(r"\s*python -m mkdocs build", line)]
    assert len(lines) == 1, "expected one mkdocs build line in .ci/run"
    argv = shlex.split(lines[0].replace('"$site"', str(site)))
    return [sys.executable, *argv[1:]]


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, env=env, timeout=300)


def test_the_ci_build_fails_on_a_warning(tmp_path):
    site = tmp_path / "site"
    (tmp_path / "docs").mkdir()
    (tmp_path / "mkdocs.yml").write_text("site_name: tiny\nnav:\n  - Home: index.md\n")
    (tmp_path / "docs" / "index.md").write_text("# Tiny\n\n[a page that is not there](missing.md)\n")
    argv = _ci_mkdocs_command(site)
    assert "--strict" in argv and "-q" not in argv and "--quiet" not in argv
    out = _run(argv, tmp_path)
    assert out.returncode != 0, out.stdout + out.stderr
    assert "missing.md" in out.stderr and "strict mode" in out.stdout + out.stderr
    # and without the broken link the same command passes: the failure was the warning
    (tmp_path / "docs" / "index.md").write_text("# Tiny\n")
    assert _run(argv, tmp_path).returncode == 0


@pytest.mark.slow
def test_the_site_builds_with_no_warning(tmp_path):
    pytest.importorskip("mkdocstrings", reason="mkdocstrings is not installed (extra [docs])")
    out = _run(_ci_mkdocs_command(tmp_path / "site"), ROOT)
    warnings = [line for line in out.stderr.splitlines() if line.startswith("WARNING")]
    assert out.returncode == 0 and warnings == [], out.stderr[-3000:]
