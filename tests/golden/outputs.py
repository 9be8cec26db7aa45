"""Golden outputs: the SHA-256 of every shipped scenario's `history.csv` and of `heliman bench`'s
`episodes.csv` for the PID baseline on each task's calm suite, as the command line writes them.

A refactoring must leave these files byte-identical; a change that alters behaviour on purpose records new
hashes with `python -m tests.golden.outputs --update`, in the same commit as the change and saying why.

Byte identity holds on one kind of processor (the math libraries pick their code by the CPU's features), so
the hashes carry the fingerprint of the machine that made them, and every file also carries the sum of
each numeric column: on another kind of CPU the test compares those sums to a relative 1e-6 instead.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import platform
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
GOLDEN_FILE = HERE / "outputs.json"


def shipped_scenarios() -> list[str]:
    """Packaged scenario names and validation case files (paths), in a fixed order."""
    from importlib import resources

    data = Path(str(resources.files("heliman_env") / "data"))
    names = sorted(p.stem for p in (data / "scenarios").glob("*.toml"))
    cases = sorted(str(p) for p in (data / "validation").glob("case*.toml"))
    return names + cases


def bench_runs() -> list[tuple[str, str]]:
    """(task, condition) of the golden bench runs: PID on the calm suite of each registered task (the
    registry's, at its newest version, on the newest suite version that scores it)."""
    from heliman_env.envs.registry import task_names

    return [(task, "calm") for task in task_names()]


def cpu_fingerprint() -> str:
    """What decides the bits of a floating-point result here: machine, CPU model and numpy's SIMD set."""
    import numpy as np

    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    simd = ",".join(sorted(np.__config__.CONFIG.get("SIMD Extensions", {}).get("found", [])))
    return f"{platform.machine()}|{model}|{simd}"


def digest(path: Path) -> dict[str, object]:
    """SHA-256 of a CSV file and the sum of each numeric column (NaN left out)."""
    raw = path.read_bytes()
    sums: dict[str, float] = {}
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        for row in reader:
            for k, v in row.items():
                try:
                    x = float(v)
                except (TypeError, ValueError):
                    continue
                if math.isfinite(x):
                    sums[k] = sums.get(k, 0.0) + x
    return {"sha256": hashlib.sha256(raw).hexdigest(), "column_sums": sums}


def key_for_scenario(name: str) -> str:
    return f"simulate:{Path(name).stem}"


def produce(workdir: Path) -> dict[str, dict[str, object]]:
    """Run every golden command through the `heliman` command line into workdir; digests by key."""
    from heliman_env.cli import main

    out: dict[str, dict[str, object]] = {}
    for name in shipped_scenarios():
        target = workdir / key_for_scenario(name).replace(":", "_")
        rc = main(["simulate", name, "--out", str(target), "--no-plot"])
        if rc != 0:
            raise RuntimeError(f"heliman simulate {name} exited {rc}")
        out[key_for_scenario(name)] = digest(target / "history.csv")
    from heliman_env.bench.suite import version_scoring

    for task, condition in bench_runs():
        target = workdir / f"bench_pid_{task}_{condition}"
        rc = main(["bench", "--task", task, "--controller", "pid", "--suite", condition, "--episodes", "100",
                   "--suite-version", version_scoring(task), "--out", str(target), "--no-plot", "--no-progress"])
        if rc != 0:
            raise RuntimeError(f"heliman bench {task} {condition} exited {rc}")
        out[f"bench:pid:{task}:{condition}"] = digest(target / "episodes.csv")
    return out


def load() -> dict[str, object]:
    return json.loads(GOLDEN_FILE.read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--update", action="store_true", help="rewrite tests/golden/outputs.json")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        outputs = produce(Path(tmp))
    if args.update:
        GOLDEN_FILE.write_text(json.dumps({"cpu": cpu_fingerprint(), "outputs": outputs}, indent=1,
                                          sort_keys=True) + "\n")
        print(f"wrote {GOLDEN_FILE} ({len(outputs)} files)")
        return 0
    golden = load()["outputs"]
    bad = [k for k, v in outputs.items() if golden.get(k, {}).get("sha256") != v["sha256"]]
    print("identical" if not bad else f"differ: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
