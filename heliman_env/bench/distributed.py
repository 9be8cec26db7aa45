"""The connection to Ray (the optional extra `ray`), for benchmark campaigns and training sweeps.

`--ray` alone starts a local Ray instance on this machine (all its cores, or `--ray-cpus N`); `--ray
ADDRESS` joins a running cluster: "auto" (the cluster this node belongs to, `ray start --head` /
`ray start --address`), "HOST:6379" (its head node) or "ray://HOST:10001" (Ray Client, from outside the
cluster). Inside a process that already called `ray.init` (a test, a notebook) that connection is used.
"""

from __future__ import annotations

from typing import Any

LOCAL = "local"  # the --ray value without an address: a new local instance
EXTRA_HINT = "install the extra: pip install 'heliman-gym[ray]' (or [all])"


def require_ray() -> Any:
    """The ray module, or a one-line error naming the extra to install."""
    try:
        import ray
    except ImportError:
        raise ValueError(f"--ray: Ray is not installed; {EXTRA_HINT}") from None
    return ray


def connect(address: str = LOCAL, num_cpus: int | None = None) -> tuple[Any, bool]:
    """(ray, started): connected to `address` (LOCAL: a new local instance of num_cpus CPUs, all by
    default); started is True when this call made the connection (the caller shuts it down)."""
    ray = require_ray()
    if ray.is_initialized():
        return ray, False
    if num_cpus is not None and (isinstance(num_cpus, bool) or not isinstance(num_cpus, int) or num_cpus < 1):
        raise ValueError(f"--ray-cpus {num_cpus!r}: must be a positive integer")
    if address == LOCAL:
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    else:
        if num_cpus is not None:
            raise ValueError("--ray-cpus sizes a local Ray instance: a cluster has the CPUs its nodes were started "
                             "with (ray start --num-cpus)")
        try:
            ray.init(address=address)
        except ConnectionError as exc:
            raise ValueError(f"--ray {address!r}: cannot connect to a Ray cluster there ({exc})") from None
    return ray, True


def cluster_cpus(ray: Any) -> int:
    """The CPUs of the connected cluster (all nodes)."""
    return int(ray.cluster_resources().get("CPU", 1))
