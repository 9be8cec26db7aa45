"""The MPC baseline (baselines/mpc.py, `--controller mpc`) on a few windy traverse scenarios: its success, its
peak probe force against the PID baseline's on the same scenarios, and its solve time per step.

    python examples/mpc.py [EPISODES]
    heliman bench --task traverse --controller mpc --suite windy --episodes 100
"""

from __future__ import annotations

import sys

from heliman_env.bench import run_bench


def main(argv: list[str] | None = None) -> int:
    args = argv if argv is not None else sys.argv[1:]
    episodes = int(args[0]) if args else 3
    for name in ("pid", "mpc"):
        r = run_bench(name, "traverse", "windy", episodes=episodes, record_traces=False)
        s = r.summary
        line = (f"{name}: success {s['success_rate']:.0%}, peak probe force {s['peak_probe_force_kN']:.1f} kN, "
                f"episode cost {s['episode_cost_s']:.2f} s")
        c = s["controller_settings"]
        if "solve_time_median_ms" in c:
            line += (f"; {c['solves']} QPs, solve time median {c['solve_time_median_ms']:.2f} ms, "
                     f"max {c['solve_time_max_ms']:.1f} ms")
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
