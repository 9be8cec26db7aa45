"""The documented tables shared by every task family's docstring and docs/environments.md: one source for
the action and observation layouts (they must match kernels.evaluate and TaskCore.apply_actions)."""

from __future__ import annotations

ACTION_TABLE = [
    ("0", "rsd_vx", "fore-aft RSD claw velocity command (deck x)", "m/s", "x 0.25 (RSD max speed)"),
    ("1", "rsd_vy", "lateral RSD claw velocity command (deck y, to port)", "m/s", "x 0.10 (RSD max speed)"),
    ("2", "float", "lateral float: engaged while > 0", "-", "-"),
    ("3", "steer", "castor mode toggle: a rising edge through 0 steps free -> lock 1 -> ... -> free", "-", "-"),
]

OBSERVATION_TABLE = [
    ("0", "x_to_goal", "goal x minus c.m. x (deck)", "m", "/ 20"),
    ("1", "probe_lateral", "probe y minus goal y (deck)", "m", "/ 1.5"),
    ("2", "sin_heading_error", "sin(heading - goal heading)", "-", "1"),
    ("3", "cos_heading_error", "cos(heading - goal heading)", "-", "1"),
    ("4", "forward_speed", "c.m. velocity along the helicopter x axis", "m/s", "/ 0.25"),
    ("5", "side_speed", "c.m. velocity along the helicopter y axis", "m/s", "/ 0.1"),
    ("6", "yaw_rate", "heading rate", "rad/s", "/ 0.05"),
    ("7", "sin_castor", "sin(castor angle), 0 = trailing", "-", "1"),
    ("8", "cos_castor", "cos(castor angle)", "-", "1"),
    ("9", "castor_rate", "castor angle rate", "rad/s", "/ 0.5"),
    ("10", "probe_deflection_x", "claw minus probe, deck x", "m", "/ 0.02"),
    ("11", "probe_deflection_y", "claw minus probe, deck y", "m", "/ 0.02"),
    ("12", "probe_force_x", "probe force, helicopter x", "N", "/ RSD max force"),
    ("13", "probe_force_y", "probe force, helicopter y", "N", "/ RSD max force"),
    ("14", "claw_vx", "claw velocity, deck x", "m/s", "/ RSD max speed x"),
    ("15", "claw_vy", "claw velocity, deck y", "m/s", "/ RSD max speed y"),
    ("16", "claw_x", "claw x within its travel", "m", "-1 .. 1 over the travel"),
    ("17", "claw_y", "claw y within its travel", "m", "-1 .. 1 over the travel"),
    ("18", "castor_locked", "tail-wheel lock engaged", "-", "0/1"),
    ("19", "lock_armed", "a lock is selected but not yet engaged", "-", "0/1"),
    ("20", "float_on", "float engaged", "-", "0/1"),
    ("21", "wind_x", "apparent wind, helicopter x", "m/s", "/ 20"),
    ("22", "wind_y", "apparent wind, helicopter y", "m/s", "/ 20"),
    ("23", "clearance", "signed clearance of the folded outline to deck edges and hangar", "m", "/ 2"),
    ("24", "time", "elapsed time / the task's episode time", "-", "1"),
    ("25", "deck_roll", "deck roll", "rad", "/ 0.1"),
    ("26", "deck_pitch", "deck pitch", "rad", "/ 0.1"),
    ("27", "hold", "steps the success condition has held / steps required", "-", "1"),
    ("28+k", "side_force_k", "tire k lateral force / (mu F_z), signed (main left, main right, tail left, tail right)",
     "-", "1"),
]


def table(rows: list[tuple[str, ...]], header: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def action_space_doc() -> str:
    return ("`Box(-1, 1, (4,), float32)`; out-of-range values are clipped, NaN or inf raise ValueError naming "
            "the component. With `action_mode=\"joystick\"` components 0 and 1 are joystick axes through the "
            "paper's Fig 14 profile (fore-aft ramp beyond a 0.1 deadband, lateral on/off beyond it).\n\n"
            + table(ACTION_TABLE, ("index", "name", "meaning", "units", "scale")))


def observation_space_doc() -> str:
    return ("`Box(-10, 10, (28 + tires,), float32)` (32 for the default aircraft), never NaN or inf; values are "
            "scaled to about [-1, 1] and clipped to +-10. Raw SI values are in `info`.\n\n"
            + table(OBSERVATION_TABLE, ("index", "name", "meaning", "units before scaling", "scale")))


REWARD_DOC = """Per step: `progress * (Phi' - Phi)` (potential-based shaping toward the goal), minus
`force * max(0, |F_P|/F_max - 0.7)/0.3`, `sliding * (fraction of tires sliding)`, `travel * (claw at a travel
limit)`, `lock * (lock side load above its limit)`, `clearance * (outline clearance < 0.1 m)`,
`effort * 0.5 |a_rsd|^2` and `time`; plus `success` on success and minus `failure` on failure. Weights:
`RewardWeights` (progress 10, force 1, sliding 0.5, travel 0.5, lock 1, clearance 0.5, effort 0.01, time 0,
success 10, failure 50), overridable with `reward_weights={...}`. `info["cost"]` counts the constraint
violations of the step (probe force above 90 % of the RSD limit, a tire sliding, a travel-limit hit, lock
side load exceeded, clearance under 0.1 m), each also as `info["cost_<name>"]`, for safe RL."""

ARGUMENTS_DOC = """- `render_mode`: None, "rgb_array" or "human" (single env; the vector env renders rgb_array frames).
- `control_period` (0.1 s): time between actions; `physics_dt` (0.01 s): RK4 step (control_period must
  be a whole multiple).
- `aircraft` ("sh60b"), `deck` ("frigate"): packaged names, .toml paths or `Aircraft`/`Deck` objects.
- `disturbance`: "calm", "windy" (mean wind 5-15 m/s from a random direction with three-sinusoid gusts of
  about 15 %), "sea_state" (windy plus deck roll 1-4 deg and pitch 0.3-1.5 deg, random periods and phases),
  "mixed" (each episode calm or windy with equal probability: for training one policy for both).
- `randomisation`: dict of (low, high) ranges: mass_scale, cg_offset_x, cg_offset_y, friction,
  rolling_resistance.
- `castor_policy`: "agent" (the steer action toggles the castor mode), "free" or "locked" (steer ignored).
- `action_mode`: "velocity" or "joystick".
- `reward_weights`: dict overriding `RewardWeights`.
- `max_episode_steps`: truncation horizon (default: the task's episode time / control_period).
- `parallel` (False): share the plant step among numba's threads (worth it for large N on an idle
  machine; results are the same bit for bit, each aircraft being computed independently)."""
