"""The trials of a training sweep: train.py's --seeds and --grid read (a seed list, config keys and their
values, or a grid file), the grid's points, a config file per point, and each trial's name, run folder and
train.py command line (`plan_trials`). agents/launch.py runs them."""

from __future__ import annotations

import itertools
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from heliman_env.model.params.schema import ParameterError, parse_toml_value, read_toml_file, short_repr

from .config import MAX_SEED, ConfigError, check_env_section, default_config_path, resolve_config
from .runs import RUNS_DIR, SweepError

CONFIGS_DIR = "configs"  # one config file per grid point
MAX_TRIALS = 1000  # trials of one sweep (seeds x grid points): each is a training run of minutes to hours
# train.py options that the sweep sets per trial (or that belong to the sweep), with how many values they take
SWEEP_OPTIONS = {"--seeds": 1, "--grid": 1, "--ray": "?", "--ray-cpus": 1, "--cpus-per-trial": 1, "--out": 1,
                 "--seed": 1, "--resume": 0, "--force": 0, "--config": 1}


def parse_seeds(text: str) -> list[int]:
    """'0,1,2' or '0-4' (or both: '0-2,7') -> [0, 1, 2, ...]; each seed once, each from 0 to MAX_SEED - 1
    (train.py's --seed), checked before a range is expanded."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        try:
            lo, _, hi = part.partition("-")
            first, last = int(lo), int(hi if hi else lo)
        except ValueError:
            raise SweepError(f"--seeds {short_repr(text)}: expected integers such as 0,1,2 or a range 0-4") from None
        if not 0 <= first <= last < MAX_SEED:
            raise SweepError(f"--seeds {short_repr(text)}: {short_repr(part)}: seeds from 0 to {MAX_SEED - 1} "
                             "(train.py --seed), a range low-high with low <= high")
        seeds.extend(range(first, last + 1))
    if not seeds or len(set(seeds)) != len(seeds):
        raise SweepError(f"--seeds {text!r}: give each seed once")
    return seeds


def option_value(argv: Sequence[str], name: str) -> str | None:
    """The value of `--name VALUE` or `--name=VALUE` in a command line (the last one), or None."""
    value = None
    for k, a in enumerate(argv):
        if a == name and k + 1 < len(argv):
            value = argv[k + 1]
        elif a.startswith(name + "="):
            value = a.split("=", 1)[1]
    return value


def _toml_values(raw: str, key: str) -> Any:
    try:
        return parse_toml_value(raw, f"--grid {key}")
    except ParameterError as exc:
        raise SweepError(str(exc)) from None


def parse_grid(items: Sequence[str]) -> dict[str, list[Any]]:
    """The config grid: each item a TOML file whose [grid] table maps dotted config keys to lists of values
    (and `config` to a list of base config files), or KEY=V1,V2 (values read as TOML; list values, such as
    net_arch, need the file form). Key -> values."""
    grid: dict[str, list[Any]] = {}
    for item in items:
        if item.endswith(".toml") and "=" not in item:
            path = Path(item)
            if not path.is_file():
                raise SweepError(f"--grid {item!r}: no such file")
            try:  # the parameter files' reader: size, UTF-8 and nesting depth checked, the file named
                data = read_toml_file(path, "grid file")
            except ParameterError as exc:
                raise SweepError(f"--grid {item}: {exc}") from None
            if set(data) != {"grid"} or not isinstance(data["grid"], dict):
                raise SweepError(f"--grid {item}: expected one table [grid] of key = [values]")
            entries = list(data["grid"].items())
        elif "=" in item:
            key, _, raw = item.partition("=")
            entries = [(key.strip(), [_toml_values(v.strip(), key.strip()) for v in raw.split(",")])]
        else:
            raise SweepError(f"--grid {item!r}: expected KEY=V1,V2 or a .toml file with a [grid] table")
        for key, values in entries:
            if not isinstance(values, list) or not values:
                raise SweepError(f"--grid {key} = {values!r}: expected a non-empty list of values")
            if key != "config" and (key.count(".") != 1 or not all(p.isidentifier() for p in key.split("."))):
                raise SweepError(f"--grid {key!r}: expected a config key SECTION.KEY (e.g. ppo.learning_rate) or "
                                 "config")
            if key in grid:
                raise SweepError(f"--grid {key!r} is given twice")
            grid[key] = values
    return grid


def grid_points(grid: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """Every combination of the grid's values (one empty point without a grid), at most MAX_TRIALS of them
    (counted before they are made)."""
    keys = list(grid)
    count = math.prod(len(v) for v in grid.values())
    if count > MAX_TRIALS:
        raise SweepError(f"--grid: {count} combinations: a sweep runs at most {MAX_TRIALS} trials")
    return [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]


def point_name(point: dict[str, Any]) -> str:
    """A folder name for a grid point: 'learning_rate=0.0001_config=traverse_residual'."""
    parts = []
    for key, value in point.items():
        text = Path(str(value)).stem if key == "config" else (repr(value) if isinstance(value, float) else str(value))
        parts.append(f"{key.split('.')[-1]}={text}")
    name = "_".join(parts)
    return "".join(c if c.isalnum() or c in "=._-+" else "-" for c in name)


def toml_text(data: dict[str, Any]) -> str:
    """A config (sections of scalar or list values) as TOML; read back by tomllib to the same data."""
    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v) if not isinstance(v, float) or math.isfinite(v) else ("nan" if v != v else
                                                                               ("inf" if v > 0 else "-inf"))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise SweepError(f"config value {v!r}: only numbers, booleans, strings and lists can be written")

    lines = []
    for section, values in data.items():
        if not isinstance(values, dict):
            raise SweepError(f"config: {section!r} is not a section")
        lines.append(f"[{section}]")
        lines += [f"{k} = {value(v)}" for k, v in values.items()]
        lines.append("")
    return "\n".join(lines)


def plan_trials(*, task: str, seeds: Sequence[int], grid: dict[str, list[Any]], base_config: str | None,
                sweep: Path, passthrough: Sequence[str], threads: int) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """The trials (seed x grid point): each one's name, seed, grid point, run folder and train.py arguments;
    and the config files to write (path -> TOML text), one per grid point that changes the config."""
    trials, configs = [], {}
    points = grid_points(grid)
    if len(points) * len(seeds) > MAX_TRIALS:
        raise SweepError(f"--seeds x --grid: {len(seeds)} seeds x {len(points)} grid points: a sweep runs at most "
                         f"{MAX_TRIALS} trials")
    for point in points:
        config_arg = base_config
        overrides = {k: v for k, v in point.items() if k != "config"}
        base = point.get("config", base_config)
        if overrides or "config" in point:
            path = Path(base) if base is not None else default_config_path(task)
            if path.is_file():
                try:
                    data = read_toml_file(path, "training config")
                except ParameterError as exc:
                    raise SweepError(f"--grid config: {exc}") from None
            elif base is None:
                data = {}  # a task without a default config file: the defaults of agents/config.py
            else:
                raise SweepError(f"--grid config {str(base)!r}: no such file")
            for key, v in overrides.items():
                section, name = key.split(".")
                data.setdefault(section, {})[name] = v
            target = sweep / CONFIGS_DIR / f"{point_name(point)}.toml"
            text = toml_text(data)
            if tomllib.loads(text) != data:
                raise SweepError(f"{target}: the config does not read back as written")
            configs[str(target)] = text
            config_arg = str(target)
            try:  # every key and value checked now, not when the trial starts
                check_env_section(resolve_config(data, f"--grid {point}"), task)
            except ConfigError as exc:
                raise SweepError(str(exc)) from None
        for seed in seeds:
            name = f"{task}-{point_name(point) + '-' if point else ''}seed{seed}"
            out = sweep / RUNS_DIR / name
            argv = [*passthrough, "--seed", str(seed), "--out", str(out)]
            if config_arg is not None:
                argv += ["--config", str(Path(config_arg).resolve())]
            if option_value(passthrough, "--torch-threads") is None:
                argv += ["--torch-threads", str(threads)]
            if option_value(passthrough, "--plant-threads") is None:
                argv += ["--plant-threads", str(threads)]
            trials.append({"name": name, "seed": int(seed), "point": point, "out": str(out), "argv": argv})
    return trials, configs


def strip_sweep_options(argv: Sequence[str]) -> list[str]:
    """train.py's command line without the options that the sweep sets per trial or that are its own."""
    out: list[str] = []
    k = 0
    argv = list(argv)
    while k < len(argv):
        a = argv[k]
        name = a.split("=", 1)[0]
        if name in SWEEP_OPTIONS:
            takes = SWEEP_OPTIONS[name]
            if "=" not in a:
                if takes == 1 or (takes == "?" and k + 1 < len(argv) and not argv[k + 1].startswith("-")):
                    k += 1
            k += 1
            continue
        out.append(a)
        k += 1
    return out
