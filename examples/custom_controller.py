"""A custom controller in about 30 lines: tow toward the goal and steer the probe onto the track with the
castor-free kinematics (psi' = (V sin psi - w cos psi) / a). Batched: one row of actions per aircraft.

    python examples/custom_controller.py                       # two calm traverse scenarios
    heliman bench --task traverse --controller examples/custom_controller.py:SteerToTrack --episodes 10
"""

from __future__ import annotations

import sys

import numpy as np

from heliman_env.controllers import Controller


class SteerToTrack(Controller):
    """Fore-aft speed proportional to the distance to go; heading-rate demand from the heading's error to a
    reference that steers the probe onto the track; w = V tan psi + a rate (a: main axle to probe)."""

    name = "steer_to_track"

    def setup(self, env) -> None:
        super().setup(env)
        core = env.unwrapped.core
        self.decode = core.decode_observation  # observation batch -> SI quantities by name
        self.vmax = core.deck.rsd_max_speed
        mains = [t.position[0] for t in core.aircraft.tires if not t.on_castor]
        self.lever = float(np.mean(mains)) - core.aircraft.probe_position[0]

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        q = self.decode(obs)
        v = np.clip(0.1 * q["x_to_goal"], -0.2, 0.2)  # m/s, slowing into the goal
        psi_ref = -np.sign(v) * np.clip(0.15 * q["probe_lateral"], -0.3, 0.3)
        rate = np.clip(0.25 * (q["heading_error"] - psi_ref), -0.08, 0.08)
        w = v * np.tan(q["heading_error"]) + self.lever * rate
        a = np.zeros((obs.shape[0], 4), dtype=np.float32)
        a[:, 0] = v / self.vmax[0]
        a[:, 1] = np.clip(w / self.vmax[1], -1.0, 1.0)
        a[:, 3] = -1.0  # steer switch off: the tail wheel stays free for steering
        return a


def main(argv: list[str] | None = None) -> int:
    from heliman_env.bench import run_bench

    episodes = int((argv if argv is not None else sys.argv[1:] or ["2"])[0])
    s = run_bench(SteerToTrack, "traverse", "calm", episodes=episodes, record_traces=False).summary
    print(f"SteerToTrack on traverse/calm: success {s['success_rate']:.0%}, peak probe force "
          f"{s['peak_probe_force_kN']:.1f} kN, episode cost {s['episode_cost_s']:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
