"""The numbers quoted in each case's discussion on the validation page.

The prose is in docs/templates/validation/caseN.md; each function here computes the values its template's
named placeholders take (kN, mm, deg, m, s as the names say; a few are ready-made markdown tables) from the
case's runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ...model import load_aircraft, load_deck
from .cases import AXLE_FRICTION_MU, BREAKAWAY_SENSITIVITY, CaseResult, History, time_window, value_at
from .checks import (
    CASE2_STEADY,
    CASE4_APPROACH,
    CASE6_FIT,
    CASE6_TOW_START,
    floated_aft_heading_mode,
    main_relaxation,
    main_tire_lengths,
    peak_breakdown,
    rolling_level,
    x_force_gain_from_eq42,
)
from .hand import hand_aircraft_tow_force, hand_lateral_compliance, hand_static_loads, hand_tire_of_type

Values = dict[str, float | str]

LATE_ROW = -40
"""The output row 4 s before the end of case 6 (0.1 s rows: t = 32.1 s), "at 32 s" in the text."""

SMOOTHED_CASE1_X_FORCE = (0.29, 0.33)
"""kN: case 1's largest x probe force while the claw works, without and with Eq 42 (mu_a = 0.3), as this
project computed it before the pre-rolling law, with Eq 16's smoothing (beta_t = 20 s/m); quoted history."""


def _moving(h: History) -> np.ndarray:
    """Case 1's rows while the claw works (the floats, 60-66 s and 80-86 s, left out)."""
    return ~(time_window(h, 60.0, 66.0) | time_window(h, 80.0, 86.0))


def _max_fx(h: History) -> float:
    """Case 1's largest |F_x,h| while the claw works, kN."""
    return float(np.abs(h["probe_fx_h"][_moving(h)]).max() / 1e3)


def _roll_along_heading(h: History) -> float:
    """The largest excursion of the c.m. along the aircraft's own axis from its start, mm."""
    c, s = math.cos(h["psi"][0]), math.sin(h["psi"][0])
    along = c * (h["x"] - h["x"][0]) + s * (h["y"] - h["y"][0])
    return float(np.abs(along).max() * 1e3)


def _case1(r: CaseResult) -> Values:
    """Case 1: the lateral force both ways, the system stiffness, the x force (pre-rolling) with and without the
    side-load terms and its breakaway-distance sensitivity, the main tire deflections before the claw moves."""
    h, ex = r.history, r.extras
    moving = _moving(h)
    d0 = np.array(r.scenario.initial.tire_deflections) * 1e3
    a, d = load_aircraft(), load_deck()
    k_probe = a.probe_stiffness[1]
    # The probe spring in series with the tires (verification table, system lateral stiffness).
    k_system = 1.0 / (1.0 / k_probe + hand_lateral_compliance(a, d))
    fx, fx_axle, fx_quad = _max_fx(h), _max_fx(ex["axle"]), _max_fx(ex["quadratic"])
    rows = ["| breakaway distance x_b | pre-rolling stiffness, all tires | max \\|F_x\\| | with Eq 42 | Eq 42 adds |",
            "|---|---|---|---|---|"]
    level = rolling_level()
    for xb in sorted((*BREAKAWAY_SENSITIVITY, d.rolling_breakaway)):
        base, axle = (h, ex["axle"]) if xb == d.rolling_breakaway else (ex[f"xb_{xb * 1e3:g}"],
                                                                         ex[f"xb_{xb * 1e3:g}_axle"])
        f0, f1 = _max_fx(base), _max_fx(axle)
        mark = " (deck file)" if xb == d.rolling_breakaway else ""
        rows.append(f"| {xb * 1e3:g} mm{mark} | {level / xb / 1e3:.0f} kN/m | {f0:.2f} kN | {f1:.2f} kN "
                    f"| {100 * (f1 / f0 - 1):+.0f} % |")
    return {
        "fy_max_kN": h["probe_fy_h"].max() / 1e3,
        "fy_min_kN": h["probe_fy_h"].min() / 1e3,
        "k_probe_MN": k_probe / 1e6,
        "k_system_MN": k_system / 1e6,
        "level_kN": level / 1e3,
        "sigma_total_kN": level / d.rolling_breakaway / 1e3,
        "breakaway_mm": d.rolling_breakaway * 1e3,
        "roll_mm": _roll_along_heading(h),
        "fx_moving_max_kN": fx,
        "fy_abs_max_kN": np.abs(h["probe_fy_h"]).max() / 1e3,
        "fx_float_max_kN": np.abs(h["probe_fx_h"][~moving]).max() / 1e3,
        "mu_a": AXLE_FRICTION_MU,
        "fx_axle_kN": fx_axle,
        "axle_gain_pct": 100 * (fx_axle / fx - 1),
        "fx_quadratic_kN": fx_quad,
        "quadratic_gain_pct": 100 * (fx_quad / fx - 1),
        "c_q": d.side_load_coefficient,
        "smoothed_kN": SMOOTHED_CASE1_X_FORCE[0],
        "smoothed_axle_kN": SMOOTHED_CASE1_X_FORCE[1],
        "smoothed_gain_pct": 100 * (SMOOTHED_CASE1_X_FORCE[1] / SMOOTHED_CASE1_X_FORCE[0] - 1),
        "sensitivity_table": "\n".join(rows),
        "d0_main_left_mm": d0[0],
        "d0_main_right_mm": d0[1],
        "main_left_at_rest_mm": value_at(h, "main_left_dy", 2.9) * 1e3,
        "main_right_at_rest_mm": value_at(h, "main_right_dy", 2.9) * 1e3,
    }


def _case2(r: CaseResult) -> Values:
    """Case 2: the claw's float, the steady x and y probe forces and the hand rolling resistance; the runs
    without float and the side-load terms' effect on each run's x force."""
    h, ex = r.history, r.extras
    w = time_window(h, *CASE2_STEADY)
    a, d = load_aircraft(), load_deck()
    loads = hand_static_loads(a, d.gravity)
    n_total = sum(hand_tire_of_type(loads[t.name], t.tire.width, t.tire.radius, t.tire.inflation_pressure,
                                    t.tire.rated_pressure, t.tire.tire_type).n for t in a.tires)
    rows = ["| run | mean \\|F_y,h\\| | F_x,h | with Eq 42 | with the quadratic form |", "|---|---|---|---|---|"]
    for label, key in (("floated (case2.toml)", ""), ("held, claw along the heading (case2_held.toml)", "held"),
                       ("held, claw path 1 deg off (case2_misaligned.toml)", "misaligned")):
        base = h if not key else ex[key]
        axle = ex[f"{key}_axle" if key else "axle"]
        quad = ex[f"{key}_quadratic" if key else "quadratic"]
        fx0 = float(np.mean(base["probe_fx_h"][w]))
        fxa, fxq = float(np.mean(axle["probe_fx_h"][w])), float(np.mean(quad["probe_fx_h"][w]))
        rows.append(f"| {label} | {np.mean(np.abs(base['probe_fy_h'][w])) / 1e3:.2f} kN | {fx0 / 1e3:.3f} kN "
                    f"| {fxa / 1e3:.3f} kN ({100 * (fxa / fx0 - 1):+.1f} %) "
                    f"| {fxq / 1e3:.3f} kN ({100 * (fxq / fx0 - 1):+.1f} %) |")
    mis = ex["misaligned"]
    gain_mis, _ = x_force_gain_from_eq42(mis, ex["misaligned_axle"], w)
    return {
        "claw_float_m": abs(h["rsd_y"][w][-1] - h["rsd_y"][w][0]),
        "fx_steady_kN": h["probe_fx_h"][w].mean() / 1e3,
        "fx_hand_kN": hand_aircraft_tow_force(a, d, 0.25) / 1e3,
        "fy_steady_kN": h["probe_fy_h"][w].mean() / 1e3,
        "peak_probe_force_kN": r.summary["peak_probe_force_kN"],
        "held_fy_kN": np.mean(np.abs(ex["held"]["probe_fy_h"][w])) / 1e3,
        "misaligned_fy_end_kN": abs(value_at(mis, "probe_fy_h", CASE2_STEADY[1])) / 1e3,
        "n_total_kN": n_total / 1e3,
        "n_delta_kN": n_total * math.radians(1.0) / 1e3,
        "misaligned_axle_gain_kN": gain_mis / 1e3,
        "mu_a": AXLE_FRICTION_MU,
        "runs_table": "\n".join(rows),
    }


def _case3(r: CaseResult) -> Values:
    """Case 3: the final heading, what carries the peak probe force, the steady turn's castor angle, force and
    deflection."""
    h, s = r.history, r.summary
    w = time_window(h, 8.0, 24.0)  # the steady turn
    b = peak_breakdown(h)
    return {
        "final_heading_deg": s["final_heading_deg"],
        "peak_probe_force_kN": s["peak_probe_force_kN"],
        "peak_probe_force_time_s": s["peak_probe_force_time_s"],
        "peak_mains_kN": abs(b["mains"]) / 1e3,
        "peak_mains_pct": 100 * abs(b["mains"] / b["probe"]),
        "peak_castor_kN": abs(b["castor"]) / 1e3,
        "peak_castor_pct": 100 * abs(b["castor"] / b["probe"]),
        "peak_inertia_kN": abs(b["inertia"]) / 1e3,
        "peak_slip_deg": abs(b["slip_deg"]),
        "peak_castor_deg": abs(b["castor_deg"]),
        "castor_turning_deg": np.degrees(h["castor"][w]).mean(),
        "fy_turning_kN": h["probe_fy_h"][w].mean() / 1e3,
        "main_left_turning_mm": h["main_left_dy"][w].mean() * 1e3,
        "final_claw_y_m": abs(h["rsd_y"][-1]),
    }


def _case4(r: CaseResult) -> Values:
    """Case 4: when the heading passes 45 deg, the final heading and castor, the tow distance, the start-up peak,
    the final approach's rate against the linearisation's heading mode."""
    h, s = r.history, r.summary
    a = time_window(h, *CASE4_APPROACH)
    rate = float(np.polyfit(h["t"][a], np.log(np.abs(h["psi"][a])), 1)[0])
    mode = floated_aft_heading_mode()
    return {
        "heading_45_time_s": float(h["t"][np.argmax(np.degrees(h["psi"]) < 45.0)]),
        "final_heading_deg": s["final_heading_deg"],
        "tow_distance_m": h["rsd_x"][0] - h["rsd_x"][-1],
        "final_castor_deg": s["final_castor_deg"],
        "peak_probe_force_kN": s["peak_probe_force_kN"],
        "approach_rate": rate,
        "heading_mode": mode,
        "approach_off_pct": 100 * abs(rate / mode - 1),
        "castor_short_deg_min": 180.0 - np.abs(np.degrees(h["castor"][a])).max(),
        "castor_short_deg_max": 180.0 - np.abs(np.degrees(h["castor"][a])).min(),
    }


def _case5(r: CaseResult) -> Values:
    """Case 5: the castor straightened forward, where it passes 90 deg when backing, its final angle, the heading."""
    h = r.history
    g = np.degrees(h["castor"])
    k = int(np.argmax(np.abs(g) > 90.0))  # the row where the castor passes 90 deg
    return {
        "castor_forward_deg": np.degrees(value_at(h, "castor", 11.0)),
        "castor_90_time_s": h["t"][k],
        "castor_90_reversed_tow_m": abs(h["rsd_x"][k] - value_at(h, "rsd_x", 13.0)),
        "final_castor_deg": g[-1],
        "max_heading_deg": np.abs(np.degrees(h["psi"])).max(),
    }


def _case6(r: CaseResult) -> Values:
    """Case 6: the initial deflections, the probe forces at rest and late in the tow, the crab, the track error,
    the relaxation of the antisymmetric main deflection against Eq 27, the start-up slip angles."""
    h = r.history
    d0 = np.array(r.scenario.initial.tire_deflections) * 1e3
    tow = time_window(h, 5.0, 33.0)
    rolled, delta = main_relaxation(h)
    sel = (rolled >= CASE6_FIT[0]) & (rolled <= CASE6_FIT[1]) & (h["t"] > CASE6_TOW_START)
    length = -1.0 / float(np.polyfit(rolled[sel], np.log(np.abs(delta[sel])), 1)[0])
    lu, lb = main_tire_lengths()
    start = int(np.argmin(np.abs(h["t"] - CASE6_TOW_START)))
    k2 = int(np.argmax(rolled >= 2.0))
    first = time_window(h, CASE6_TOW_START, CASE6_TOW_START + 2.0)
    slips = np.degrees(np.concatenate([h[f"{n}_slip"][first] for n in ("main_left", "main_right")]))
    a = load_aircraft()
    return {
        "d0_main_left_mm": d0[0],
        "d0_main_right_mm": d0[1],
        "d0_tail_left_mm": d0[2],
        "d0_tail_right_mm": d0[3],
        "probe_fy_at_rest_kN": value_at(h, "probe_fy_h", 2.9) / 1e3,
        "tail_probe_fy_at_rest_kN": value_at(h, "tail_probe_fy", 2.9) / 1e3,
        "tail_probe_fy_32s_kN": h["tail_probe_fy"][LATE_ROW] / 1e3,
        "probe_fy_towing_min_kN": h["probe_fy_h"][tow].min() / 1e3,
        "probe_fy_32s_kN": h["probe_fy_h"][LATE_ROW] / 1e3,
        "heading_32s_deg": np.degrees(h["psi"][LATE_ROW]),
        "main_left_32s_mm": h["main_left_dy"][LATE_ROW] * 1e3,
        "max_y_mm": np.abs(h["y"]).max() * 1e3,
        "relax_length_m": length,
        "l_u_m": lu,
        "l_b_m": lb,
        "antisym_2m": delta[k2] / delta[start],
        "eq27_2m": math.exp(-2.0 / lu),
        "main_left_start_mm": h["main_left_dy"][start] * 1e3,
        "main_right_start_mm": h["main_right_dy"][start] * 1e3,
        "main_left_2m_mm": h["main_left_dy"][k2] * 1e3,
        "main_right_2m_mm": h["main_right_dy"][k2] * 1e3,
        "start_slip_deg": float(np.abs(slips).max()),
        "start_vy_mm_s": float(np.abs(h["vy"][first]).max() * 1e3),
        "start_vx_max_m_s": float(h["vx"][first].max()),
        "probe_ringing_hz": math.sqrt(a.probe_stiffness[0] / a.total_mass) / (2.0 * math.pi),
    }


_VALUES: dict[int, Callable[[CaseResult], Values]] = {1: _case1, 2: _case2, 3: _case3, 4: _case4, 5: _case5,
                                                     6: _case6}


def discussion_values(r: CaseResult) -> Values:
    """The values of the placeholders in case r.number's discussion template (numbers as floats, tables as
    markdown text)."""
    return {key: value if isinstance(value, str) else float(value) for key, value in _VALUES[r.number](r).items()}
