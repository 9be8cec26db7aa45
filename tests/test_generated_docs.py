"""The docs say what the code has: docs/environments.md is the text its generator makes from the registered
tasks (their reward, cost, failure, observation and condition tables are generated from the declarations),
and every env id the repository's docs, data files and source name is a registered one."""

from __future__ import annotations

import re
import subprocess
import sys

from heliman_env.envs.registry import TASKS, task_names
from tests import ROOT

sys.path.insert(0, str(ROOT))


def test_the_environments_page_is_what_the_declarations_generate():
    from docs.generate_env_docs import page_text

    page = (ROOT / "docs" / "environments.md").read_text()
    assert page == page_text(), "docs/environments.md is stale: run python docs/generate_env_docs.py"


def _env_id_pattern() -> re.Pattern[str]:
    titles = "|".join(sorted({t.title for t in TASKS.values()}))
    return re.compile(rf"(?<![\w/])(?:HeliMan/)?({titles})-v(\d+)\b")


def test_every_env_id_the_repository_names_is_registered():
    pattern = _env_id_pattern()
    files = subprocess.run(["git", "ls-files", "*.md", "*.toml", "*.yml", "*.py", "*.cff"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    registered = {f"{t.title}-v{t.version}" for t in TASKS.values()}
    bad = []
    for name in files:
        if name.startswith("tests/"):  # tests name removed ids on purpose, to see them refused
            continue
        for k, line in enumerate((ROOT / name).read_text(errors="replace").splitlines(), 1):
            bad += [f"{name}:{k}: {m.group(0)}" for m in pattern.finditer(line)
                    if f"{m.group(1)}-v{m.group(2)}" not in registered]
    assert bad == []


def test_the_id_check_can_fail():
    pattern = _env_id_pattern()
    assert [m.group(0) for m in pattern.finditer('gym.make("HeliMan/Traverse-v0"); Stow-v7 and Traverse-v1')] == [
        "HeliMan/Traverse-v0", "Stow-v7", "Traverse-v1"]
    assert len(task_names()) >= 3


def test_no_shipped_file_records_a_machine_path():
    """Shipped files (the pretrained policies' config.json, results, docs, data) name files by their place
    in the repository or by the user's own relative paths, never a folder of the machine that made them."""
    pattern = re.compile(r"(?<![\w.])/(?:tmp|work|home|root|Users|private/var)/[\w.-]")
    files = subprocess.run(["git", "ls-files", "*.json", "*.md", "*.toml", "*.yml", "*.csv", "*.cff", "*.txt"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    bad = [f"{name}: {m.group(0)}" for name in files if not name.startswith("tests/")
           for m in pattern.finditer((ROOT / name).read_text(errors="replace"))]
    assert bad == []
    assert pattern.search('"source": "/work/wt-camp/agents/configs/stow.toml"')  # the check can fail
