"""The controller protocol and the controller registry, at the bottom of the import graph (standard library
and numpy only): the benchmark harness, the simulator, the agents and the baselines all meet here.

A controller is batched: `act(obs, info) -> actions` with obs of shape (N, obs_dim), info the vector env's
info dict (raw SI quantities) and actions of shape (N, 4) in [-1, 1] (`__call__` is `act`). Besides:

- `setup(env)`: called once with the native vector env (or a single env seen as one, `num_envs = 1`)
  before the first reset. A controller may read `env.unwrapped.core`: the task (`core.task`), the aircraft
  and deck, the control period, `core.decode_observation(obs)` (SI quantities from observations) and, for
  the raw state, `core.plant.readout` (the plant's measurement vector, heliman_env.model.readout).
- `reset(mask)`: a bool array (N,) marks the envs that start a new episode (all of them after a reset),
  whose integrators, filters and phases the controller clears.
- `describe()`: settings worth recording in summary.json.
- attributes read before the env is built: `action_mode` ("velocity", or "joystick": the harness wraps the
  env in `JoystickVectorActions`) and `actions` ("full": RSD velocities, float and steer switches; "rsd":
  the velocities only, castor free and float off), and optionally `env_settings`, a dict of env keyword
  arguments the controller needs (a trained policy's control_period, physics_dt, actions, switch_time),
  which the benchmark harness applies.

Controllers are named in the registry: every entry point of the group "heliman.controllers" of the
installed distributions (this project registers zero and random, defined here, pid, lqr and operator from
baselines/ and ppo from agents/; a third-party package registers its own in its pyproject.toml). A
factory whose `takes_argument` is true is named "NAME:ARGUMENT" (for example "ppo:runs/traverse", the run
folder). On the command line a controller may also be "path/to/file.py:Class", a class that must subclass
`Controller` (the path relative to the working directory; docs/control.md, "Plug-in controllers").
"""

from __future__ import annotations

import importlib.util
import inspect
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from .errors import HeliManInputError

ENTRY_POINT_GROUP = "heliman.controllers"


class ControllerError(HeliManInputError):
    """A controller cannot be made or set up: an unknown name or option, a missing or bad file (a config, a
    run folder), a controller that does not fit the task. The message names the controller."""


class Controller:
    """Base class of batched controllers (see the module docstring)."""

    name = "controller"
    action_mode = "velocity"
    actions = "full"
    takes_argument = False

    def setup(self, env: Any) -> None:
        self.num_envs = int(env.num_envs)

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Clear per-env memory of the envs in mask (all if None)."""

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return self.act(obs, info)

    def describe(self) -> dict[str, Any]:
        """Settings worth recording in summary.json."""
        return {}


class ZeroController(Controller):
    """Commands nothing: the RSD holds still, no float, the castor mode is never changed."""

    name = "zero"

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return np.zeros((obs.shape[0], 4), dtype=np.float32)


class RandomController(Controller):
    """Uniform random actions in [-1, 1] from its own seeded generator, held for `hold` steps."""

    name = "random"

    def __init__(self, seed: int = 0, hold: int = 10) -> None:
        if isinstance(hold, bool) or not isinstance(hold, int) or hold < 1:
            raise ControllerError(f"random controller option hold={hold!r}: must be a positive integer")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise ControllerError(f"random controller option seed={seed!r}: must be an integer")
        self.seed = int(seed)
        self.hold = hold
        self.rng = np.random.default_rng(self.seed)
        self._a: np.ndarray | None = None
        self._k = 0

    def reset(self, mask: np.ndarray | None = None) -> None:
        if mask is None or self._a is None:
            self.rng = np.random.default_rng(self.seed)
            self._k = 0

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        n = obs.shape[0]
        if self._a is None or self._a.shape[0] != n or self._k % self.hold == 0:
            self._a = self.rng.uniform(-1.0, 1.0, size=(n, 4)).astype(np.float32)
        self._k += 1
        return self._a.copy()

    def describe(self) -> dict[str, Any]:
        return {"seed": self.seed, "hold": self.hold}


BUILTIN: dict[str, type[Controller]] = {"zero": ZeroController, "random": RandomController}
"""Registered by entry point like every controller; also here so that they work from a source tree that
is not installed."""


def registered() -> dict[str, Any]:
    """The controller names of the registry: the entry points of the group (and the built-ins)."""
    out: dict[str, Any] = {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}
    for name, cls in BUILTIN.items():
        out.setdefault(name, cls)
    return out


def controller_names() -> list[str]:
    """Registered names, with ":ARG" for the factories that take an argument (needs no import)."""
    return sorted(registered())


def _factory(name: str) -> Any:
    entry = registered().get(name)
    if entry is None:
        raise ControllerError(f"unknown controller {name!r}: use one of {controller_names()} (or, on the command line, "
                         "path/to/file.py:Class)")
    if isinstance(entry, metadata.EntryPoint):
        try:
            return entry.load()
        except ImportError as exc:
            raise ControllerError(f"controller {name!r} ({entry.value}) cannot be loaded: {exc}; install the project's "
                             "extra that provides it ([rl] for ppo, [control] for lqr)") from None
    return entry


def load_controller_file(spec: str) -> type[Controller]:
    """The class named by "path/to/file.py:Class" (a Controller subclass). The path is relative to the
    current working directory (or absolute, `~` expanded); the file is executed as a module with its own
    folder first on sys.path while it runs, so that it can import the modules beside it."""
    path_text, _, cls_name = spec.rpartition(":")
    path = Path(path_text).expanduser()
    resolved = (Path.cwd() / path).resolve() if not path.is_absolute() else path.resolve()
    if not resolved.is_file():
        raise ControllerError(f"controller file {path_text!r} does not exist (looked for {str(resolved)!r}, relative "
                              f"to the working directory {str(Path.cwd())!r}; given as {spec!r})")
    if not cls_name.isidentifier():
        raise ControllerError(f"controller {spec!r}: {cls_name!r} is not a class name (path/to/file.py:Class)")
    module_name = f"heliman_user_controller_{abs(hash(resolved))}"
    module_spec = importlib.util.spec_from_file_location(module_name, resolved)
    if module_spec is None or module_spec.loader is None:
        raise ControllerError(f"controller file {str(resolved)!r} cannot be loaded as Python")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module
    folder = str(resolved.parent)
    sys.path.insert(0, folder)
    try:
        module_spec.loader.exec_module(module)
    except SyntaxError as exc:
        sys.modules.pop(module_name, None)
        raise ControllerError(f"controller file {str(resolved)!r}: not valid Python: {exc}") from None
    finally:
        if folder in sys.path:
            sys.path.remove(folder)
    cls = getattr(module, cls_name, None)
    if not (inspect.isclass(cls) and issubclass(cls, Controller)):
        found = sorted(n for n, v in vars(module).items() if inspect.isclass(v) and issubclass(v, Controller)
                       and v is not Controller)
        raise ControllerError(f"controller {spec!r}: {cls_name!r} in {resolved!s} is not a subclass of "
                              f"heliman_env.controllers.Controller (its Controller classes: {found or 'none'})")
    return cls


def _instantiate(factory: Any, label: str, options: dict[str, Any], args: tuple[Any, ...] = ()) -> Any:
    if options:
        try:
            sig = inspect.signature(factory)
        except (TypeError, ValueError):
            sig = None
        if sig is not None and not any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
            allowed = [n for n, p in sig.parameters.items() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
            allowed = allowed[len(args):]
            unknown = sorted(set(options) - set(allowed))
            if unknown:
                raise ControllerError(f"controller {label!r}: unknown option {unknown[0]!r}; allowed: "
                                      f"{allowed or 'none'}")
    try:
        return factory(*args, **options)
    except HeliManInputError:
        raise
    except TypeError as exc:
        raise ControllerError(f"controller {label!r}: bad options {options}: {exc}") from None
    except (ValueError, OSError) as exc:  # a bad option value, config file or run folder (see setup_controller)
        raise ControllerError(f"controller {label!r}: {_reason(exc)}") from exc


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return f"{exc.strerror}: {exc.filename!r}" if exc.filename else exc.strerror
    return str(exc) or type(exc).__name__


def setup_controller(controller: Any, env: Any, label: str) -> None:
    """Call the controller's setup(env), if it has one. A ValueError or OSError it raises is taken as the
    controller not fitting the env or a bad file of it (another task's or observation space's policy, a
    config the task lacks) and becomes a ControllerError naming it; anything else is a bug and propagates."""
    if not hasattr(controller, "setup"):
        return
    try:
        controller.setup(env)
    except HeliManInputError:
        raise
    except (ValueError, OSError) as exc:
        task = getattr(getattr(getattr(env, "unwrapped", env), "core", None), "task", None)
        on = f" on {task.env_id}" if task is not None else ""
        raise ControllerError(f"controller {label!r} cannot run{on}: {_reason(exc)}") from exc


def make_controller(spec: str | type | Any, options: dict[str, Any] | None = None, *,
                    allow_files: bool = False) -> Any:
    """A controller from a registered name ("pid", "ppo:RUN"), a Controller class or instance, a plain function
    (obs, info) -> actions, or with `allow_files` (the command line only) "path/to/file.py:Class"; `options`
    are keyword arguments.
    Unknown names and options raise ValueError naming what is allowed."""
    options = dict(options or {})
    if isinstance(spec, Controller):
        if options:
            raise ControllerError("options cannot be applied to a controller instance")
        return spec
    if inspect.isclass(spec):
        if not issubclass(spec, Controller):
            raise ControllerError(f"controller class {spec.__name__!r} is not a subclass of Controller")
        return _instantiate(spec, spec.__name__, options)
    if not isinstance(spec, str):
        if callable(spec):  # a plain function (obs, info) -> actions, from Python code
            if options:
                raise ControllerError("options cannot be applied to a controller function")
            return spec
        raise ControllerError(f"controller {spec!r}: give a registered name, a Controller class or instance")
    path, sep, _cls = spec.rpartition(":")
    if sep and path.endswith(".py"):
        if not allow_files:
            raise ControllerError(f"controller {spec!r}: a controller file is allowed on the command line only; "
                             f"registered names: {controller_names()}")
        return _instantiate(load_controller_file(spec), spec, options)
    name, _, argument = spec.partition(":")
    factory = _factory(name)
    takes = bool(getattr(factory, "takes_argument", False))
    if takes and not argument:
        raise ControllerError(f"controller {name!r} needs an argument: {name}:VALUE (for ppo, the run folder)")
    if argument and not takes:
        raise ControllerError(f"controller {name!r} takes no argument (got {spec!r})")
    return _instantiate(factory, spec, options, (argument,) if takes else ())


def controller_name(controller: Any, spec: Any = None) -> str:
    if isinstance(spec, str):
        return spec
    return str(getattr(controller, "name", None) or getattr(controller, "__name__", None) or type(controller).__name__)
