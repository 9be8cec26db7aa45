"""The connection to Ray (the optional extra `ray`), for benchmark campaigns and training sweeps.

`--ray` alone starts a local Ray instance on this machine (all its cores, or `--ray-cpus N`); `--ray
ADDRESS` joins a running cluster: "auto" (the cluster this node belongs to, `ray start --head` /
`ray start --address`), "HOST:6379" (its head node) or "ray://HOST:10001" (Ray Client, from outside the
cluster). Inside a process that already called `ray.init` (a test, a notebook) that connection is used.
"""

from __future__ import annotations

import socket
from typing import Any

from ..model.params import ParameterError

LOCAL = "local"  # the --ray value without an address: a new local instance
MAX_CPUS = 1024  # --ray-cpus of a local instance: Ray starts worker processes up to it
EXTRA_HINT = "install the extra: pip install 'heliman-gym[ray]' (or [all])"


def require_ray() -> Any:
    """The ray module, or a one-line error naming the extra to install."""
    try:
        import ray
    except ImportError:
        raise ParameterError(f"--ray: Ray is not installed; {EXTRA_HINT}") from None
    return ray


def connect(address: str = LOCAL, num_cpus: int | None = None) -> tuple[Any, bool]:
    """(ray, started): connected to `address` (LOCAL: a new local instance of num_cpus CPUs, all by
    default); started is True when this call made the connection (the caller shuts it down)."""
    ray = require_ray()
    if ray.is_initialized():
        return ray, False
    if num_cpus is not None and (isinstance(num_cpus, bool) or not isinstance(num_cpus, int)
                                 or not 1 <= num_cpus <= MAX_CPUS):
        raise ParameterError(f"--ray-cpus {num_cpus!r}: must be an integer from 1 to {MAX_CPUS}")
    if address == LOCAL:
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    else:
        if num_cpus is not None:
            raise ParameterError("--ray-cpus sizes a local Ray instance: a cluster has the CPUs its nodes were started "
                             "with (ray start --num-cpus)")
        check_address(address)
        try:
            ray.init(address=address)
        except ConnectionError as exc:
            raise ParameterError(f"--ray {address!r}: cannot connect to a Ray cluster there ({exc})") from None
    return ray, True


CONNECT_TIMEOUT_S = 5.0
"""How long `--ray HOST:PORT` waits for anything to answer at that address before it gives up (Ray itself
retries for minutes)."""


def check_address(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """A cluster address `HOST:PORT` or `ray://HOST:PORT` answers a TCP connection within `timeout` s
    (ParameterError naming the address otherwise); "auto" and other forms are left to Ray."""
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        if address != "auto" and "://" not in address.removeprefix("ray://"):
            raise ParameterError(f"--ray {address!r}: expected auto, HOST:PORT or ray://HOST:PORT")
        return
    if not 0 < int(port) < 65536:
        raise ParameterError(f"--ray {address!r}: port {port} is not a TCP port (1 to 65535)")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as exc:
        reason = "no answer" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise ParameterError(f"--ray {address!r}: cannot reach a Ray cluster there ({reason} within {timeout:g} s): "
                             "start it (ray start --head) or give its address") from None


def remote_cause(exc: BaseException) -> BaseException:
    """The exception a Ray task raised, out of Ray's wrappers (RayTaskError and the errors of the tasks it
    depended on): its message without the worker's traceback and colour codes, its attributes kept."""
    seen = set()
    while getattr(exc, "cause", None) is not None and id(exc) not in seen:
        seen.add(id(exc))
        exc = exc.cause
    return exc


def cluster_cpus(ray: Any) -> int:
    """The CPUs of the connected cluster (all nodes)."""
    return int(ray.cluster_resources().get("CPU", 1))
