"""HeliMan-Gym: shipboard helicopter deck-handling simulator and Gymnasium benchmark.

`import heliman_env` registers every task of the registry (heliman_env.envs.registry.TASKS) with Gymnasium:
HeliMan/Straighten-v1, HeliMan/Traverse-v1 and HeliMan/Stow-v1. The plant as python-control systems for
control design (heliman_env.model.systems, docs/control.md): `nonlinear_system`, `steady_tow`, `linearize`,
`reduce_model`.

Worker processes (SB3's SubprocVecEnv, multiprocessing) know the ids where the package is imported in
them: a forked worker inherits it; a forkserver worker (SubprocVecEnv's default on Linux) forks from a server
that this import adds the package to the preload list of (`_preload_in_forkserver`); a spawned worker
re-imports the main script, and so knows the ids when the script imports heliman_env at its top. Anywhere
else (the import inside a function under spawn, an interactive session or a notebook under spawn) the
module-prefixed id `"heliman_env:HeliMan/Traverse-v1"` makes Gymnasium import the package in the worker.
"""

from . import envs  # noqa: F401  (registers the tasks)
from ._version import __version__
from .errors import HeliManInputError
from .model.systems import linearize, nonlinear_system, reduce_model, steady_tow


def _preload_in_forkserver() -> None:
    """Add this package to the modules that multiprocessing's forkserver imports when it starts, so that
    its workers (forked from it) know the ids, as forked workers do. No effect on a forkserver already
    running, nor where the platform has none."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return
    import multiprocessing.forkserver as forkserver

    modules = list(getattr(forkserver._forkserver, "_preload_modules", ["__main__"]))
    if __name__ not in modules:
        forkserver.set_forkserver_preload([*modules, __name__])


_preload_in_forkserver()

__all__ = ["HeliManInputError", "__version__", "linearize", "nonlinear_system", "reduce_model", "steady_tow"]
