"""Convert a pickled SB3 run folder you trust (model.zip and vecnormalize.pkl, as SB3 or HeliMan-Gym 0.1
write them, or an rl-zoo3 run folder logs/ALGO/ENV_ID with ENV.zip and ENV/vecnormalize.pkl) into the
data-only format that HeliMan-Gym loads (agents/checkpoint.py).

    python -m agents.convert --trust-pickle SRC DST [--algo ppo]

For an rl-zoo3 run the algorithm and the env id come from its args.yml and the env settings from the
env_kwargs of its config.yml (recorded in DST's manifest, as train.py records them).

Opening SRC unpickles it: a pickle can run any code, so this command refuses without --trust-pickle, and
is the only place in the project that unpickles. DST gets policy.pt, normalization.npz (if SRC has
vecnormalize.pkl), manifest.json, and SRC's config.json if there is one.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from .checkpoint import ACTIVATIONS, Normalization, PolicyFileError, save_model


def _activation_name(fn: object) -> str:
    name = getattr(fn, "__name__", str(fn)).lower()
    if name not in ACTIVATIONS:
        raise PolicyFileError(f"activation {name!r} of the source policy: allowed {list(ACTIVATIONS)}")
    return name


def _zoo_source(src: Path) -> tuple[Path, Path | None, str, dict]:
    """An rl-zoo3 run's model zip, vecnormalize.pkl (or None), algorithm and the env record of its settings."""
    import gymnasium as gym

    import heliman_env  # noqa: F401  (registers the tasks)

    from .checkpoint import env_record
    from .zoo import read_zoo_run

    run = read_zoo_run(src, normalization_converted=True)
    norm = run.params_dir / "vecnormalize.pkl" if run.params_dir is not None else None
    env = gym.make(run.env_id, **(run.env_kwargs or {}))
    record = env_record(env.unwrapped.core)
    env.close()
    return run.model_zip, norm if norm is not None and norm.is_file() else None, run.algorithm, record


def convert(src: Path, dst: Path, algorithm: str | None = "ppo", extra: dict | None = None, *,
            trust_pickle: bool = False) -> dict:
    """Load SRC (TRUSTED: this unpickles) and save it as data into DST; returns DST's manifest. For an
    rl-zoo3 run folder the algorithm is its own (`algorithm` None, or the same). Refuses unless the caller
    says it trusts SRC (`trust_pickle=True`, the command's --trust-pickle)."""
    if not trust_pickle:
        raise PolicyFileError(f"{src}: converting unpickles it, which can execute code: pass trust_pickle=True "
                              "only for a folder you trust")
    import pickle

    from .checkpoint import algorithm_class
    from .zoo import is_zoo_run

    record: dict = {}
    if is_zoo_run(src):
        model_path, norm_path, zoo_algorithm, record = _zoo_source(src)
        if algorithm not in (None, zoo_algorithm):
            raise PolicyFileError(f"{src}: an rl-zoo3 {zoo_algorithm} run, not {algorithm} "
                                  f"(give --algo {zoo_algorithm})")
        algorithm = zoo_algorithm
    else:
        model_path = src / "model.zip" if src.is_dir() else src
        norm_path = model_path.parent / "vecnormalize.pkl"
        algorithm = algorithm or "ppo"
    if not model_path.is_file():
        raise PolicyFileError(f"{src}: no model.zip to convert")
    model = algorithm_class(algorithm).load(model_path, device="cpu")  # trusted: unpickles the data entry
    kwargs = dict(model.policy_kwargs)
    data = {k: v for k, v in kwargs.items() if k not in ("activation_fn",)}
    net_args = getattr(model.policy, "net_args", {})  # the off-policy policies keep their defaults here
    data["activation"] = _activation_name(kwargs.get("activation_fn") or getattr(model.policy, "activation_fn", None)
                                          or net_args.get("activation_fn"))
    normalization = None
    if norm_path is not None and norm_path.is_file():
        with open(norm_path, "rb") as fh:
            normalization = Normalization.of(pickle.load(fh))  # trusted: unpickles
    dst.mkdir(parents=True, exist_ok=True)
    manifest = save_model(model, dst, algorithm=algorithm, policy_kwargs=data, normalization=normalization,
                          extra={"converted_from": str(src), **record, **(extra or {})})
    config = model_path.parent / "config.json"
    if config.is_file():
        shutil.copyfile(config, dst / "config.json")
    return manifest


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.convert", description=__doc__.split("\n\n")[0])
    ap.add_argument("src", help="run folder with model.zip (and vecnormalize.pkl)")
    ap.add_argument("dst", help="new folder for the data-only policy")
    ap.add_argument("--trust-pickle", action="store_true", help="I trust SRC: unpickle it (it can run code)")
    ap.add_argument("--algo", default=None,
                    help="the SB3 algorithm of SRC (default ppo; an rl-zoo3 run's own from its args.yml)")
    args = ap.parse_args(argv)
    if not args.trust_pickle:
        print("agents.convert: error: opening a pickled model can execute code; give --trust-pickle only for a "
              "folder you trust", file=sys.stderr)
        return 2
    dst = Path(args.dst)
    if dst.exists() and any(dst.iterdir()):
        print(f"agents.convert: error: {dst} exists and is not empty", file=sys.stderr)
        return 2
    try:
        manifest = convert(Path(args.src), dst, args.algo, trust_pickle=True)
    except PolicyFileError as exc:
        print(f"agents.convert: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {dst}: {manifest['algorithm']} policy, {manifest['num_timesteps']} timesteps, files "
          f"{sorted(manifest['files'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
