"""Train an SB3 agent on a HeliMan task from a source checkout: the same command as `heliman train` (the code is
agents/training.py; see its docstring and docs/training.md).

    python train.py --task traverse --total-timesteps 1500000 --n-envs 16 --seed 0 --out runs/traverse-ppo
"""

from __future__ import annotations

import sys
from pathlib import Path

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from agents.training import (  # noqa: F401  (re-exported for scripts and tests)
    CHECKPOINTS,
    EVAL_SEED,
    MAX_SEED,
    TRAIN_SEED_STRIDE,
    TimedVecEnv,
    checkpoint_folders,
    newest_valid_checkpoint,
    parse_args,
    run,
    write_learning_curve,
)


def main(argv: list[str] | None = None) -> int:  # a sweep's trials run this file
    from agents.training import main as train_main

    return train_main(argv, trainer=[str(Path(__file__).resolve())])


if __name__ == "__main__":
    sys.exit(main())
