"""The controller interface of the benchmark harness, the trivial controllers, and name resolution.

A controller is a batched callable: `controller(obs, info) -> actions` with obs of shape (N, obs_dim),
info the vector env's info dict (raw SI quantities, see `TaskCore.info_arrays`) and actions of shape
(N, 4) in [-1, 1]. Optional methods:

- `setup(env)`: called once with the (native, batched) vector env before the first reset; a controller
  may read `env.unwrapped.core` (task spec, aircraft, deck, control period) and, for raw state,
  `env.unwrapped.core.plant` (the batched `heliman_env.model.Plant`).
- `reset(mask)`: called with a bool array (N,) marking the envs that start a new episode (all of them
  after `env.reset`), so the controller clears their integrators, filters and phases.

Optional attributes read before the env is built: `action_mode` ("velocity" or "joystick") and
`castor_policy` ("agent", "free", "locked"); both default to the env defaults.

Controllers are named (`CONTROLLERS`), "ppo:RUN" (a train.py run folder), or given by import path
"package.module:Class"; options are
keyword arguments of the class (strings from the command line are parsed as TOML values).
"""

from __future__ import annotations

import importlib
import inspect
from typing import Any

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

CONTROLLERS: dict[str, str] = {
    "pid": "baselines.pid:PIDController",
    "lqr": "baselines.lqr:LQRController",
    "operator": "baselines.operator:OperatorController",
    "zero": "heliman_env.bench.controller:ZeroController",
    "random": "heliman_env.bench.controller:RandomController",
}
"""Controller names accepted by `heliman bench --controller` (import paths resolved on use, so the
harness does not import the baselines package unless a baseline is asked for)."""


class Controller:
    """Base class for batched controllers (subclassing it is optional: any callable works)."""

    name = "controller"
    action_mode = "velocity"
    castor_policy = "agent"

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
        if not isinstance(hold, int) or hold < 1:
            raise ValueError(f"random controller option hold={hold!r}: must be a positive integer")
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


def parse_options(pairs: list[str] | None) -> dict[str, Any]:
    """`key=value` strings to keyword arguments; values are read as TOML (numbers, booleans, strings,
    arrays), falling back to the raw string."""
    out: dict[str, Any] = {}
    for item in pairs or []:
        if "=" not in item:
            raise ValueError(f"controller option {item!r}: expected key=value")
        key, raw = (s.strip() for s in item.split("=", 1))
        if not key.isidentifier():
            raise ValueError(f"controller option {item!r}: {key!r} is not a valid option name")
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        out[key] = value
    return out


def resolve_controller_class(spec: str) -> type:
    """A controller class from a name in CONTROLLERS or an import path 'module:Class'."""
    path = CONTROLLERS.get(spec, spec)
    if ":" not in path:
        raise ValueError(f"unknown controller {spec!r}: use one of {sorted(CONTROLLERS)} or an import path "
                         "'package.module:Class'")
    module_name, _, attr = path.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise ValueError(f"controller {spec!r}: cannot import module {module_name!r} ({exc})") from None
    try:
        obj = getattr(module, attr)
    except AttributeError:
        raise ValueError(f"controller {spec!r}: module {module_name!r} has no attribute {attr!r}") from None
    if not callable(obj):
        raise ValueError(f"controller {spec!r}: {path} is not callable")
    return obj


def make_controller(spec: str | Any, options: dict[str, Any] | None = None) -> Any:
    """Build a controller from a name, an import path, a class or an instance, with keyword options.
    "ppo:RUN" loads the PPO policy of a train.py run folder (agents.load_policy).

    Unknown options raise ValueError naming the allowed ones."""
    options = dict(options or {})
    if isinstance(spec, str) and spec.startswith("ppo:"):
        run = spec[4:]
        if not run:
            raise ValueError("controller 'ppo:' needs a run folder: ppo:runs/NAME")
        try:
            from agents import load_policy
        except ModuleNotFoundError as exc:
            raise ValueError(f"controller {spec!r}: cannot import agents ({exc}); install the [rl] extra") from None
        return load_policy(run, **options)
    if not isinstance(spec, (str, type)):
        if options:
            raise ValueError("options cannot be applied to a controller instance")
        if not callable(spec):
            raise ValueError(f"controller {spec!r} is not callable")
        return spec
    cls = resolve_controller_class(spec) if isinstance(spec, str) else spec
    if options:
        try:
            sig = inspect.signature(cls)
        except (TypeError, ValueError):
            sig = None
        if sig is not None and not any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
            allowed = [n for n, p in sig.parameters.items() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
            unknown = sorted(set(options) - set(allowed))
            if unknown:
                raise ValueError(f"controller {getattr(cls, '__name__', spec)!r}: unknown option {unknown[0]!r}; "
                                 f"allowed: {allowed or 'none'}")
    try:
        return cls(**options)
    except TypeError as exc:
        raise ValueError(f"controller {getattr(cls, '__name__', spec)!r}: bad options {options}: {exc}") from None


def controller_name(controller: Any, spec: Any = None) -> str:
    if isinstance(spec, str):
        return spec
    return str(getattr(controller, "name", None) or getattr(controller, "__name__", None) or type(controller).__name__)
