"""The behaviour the paper describes for each validation case, evaluated on the case's run.

Linn and Langlois (2006) publish no measured time histories to overlay (their figures plot measurements, but
no values are given in the text), so nothing here is compared with experiment. Each case is judged by what
the paper says happens (section III.C, Figs 18-25), and every `Check` says what kind of test it is:

- "behaviour": a property of the simulated system that the paper describes and that a wrong model could
  fail (the castor swinging round, the main tires balancing, a relaxation length);
- "hand": a number of the run against an independent hand calculation (heliman_env/sim/validation/hand.py);
- "consistency": a law of the model itself holding in the run (the float law, a static force balance, the
  nonlinear run following the model's own linearisation): it cannot fail on a wrong tire or body model;
- "input": a property of the scripted inputs (the claw's strokes, speeds and travel), true by construction.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ...model import load_aircraft, load_deck
from ...model.linear import trim
from .cases import AXLE_FRICTION_MU, Check, History, row_at, time_window, value_at
from .hand import hand_aircraft_tow_force, hand_static_loads, hand_tire_of_type


def _mm(values: np.ndarray) -> str:
    """Deflections (mm) as a signed tuple with two decimals."""
    return "(" + ", ".join(f"{v:+.2f}" for v in values) + ")"


RSD_FORCE_LIMIT = 25e3
"""N: the frigate deck file's RSD force limit, which the case 1 probe force must stay below."""

TIRES = ("main_left", "main_right", "tail_left", "tail_right")
MAINS = ("main_left", "main_right")


def _deflections_mm(h: History, row: int) -> np.ndarray:
    """The four tires' lateral deflections at an output row, mm."""
    return np.array([h[f"{n}_dy"][row] for n in TIRES]) * 1e3


def main_tire_lengths() -> tuple[float, float]:
    """The default main tire's relaxation length L_u (Eq 21) and build-up length L_b = N / K_y = L_y + L_h
    (Eqs 20-23) at its static load, m, by hand."""
    a, d = load_aircraft(), load_deck()
    t = a.tires[0]
    ht = hand_tire_of_type(hand_static_loads(a, d.gravity)[t.name], t.tire.width, t.tire.radius,
                           t.tire.inflation_pressure, t.tire.rated_pressure, t.tire.tire_type)
    return ht.lu, ht.n / ht.k


def rolling_level() -> float:
    """mu_rr W, N: the aircraft's rolling-resistance level on the frigate deck (Eq 16, steady rolling)."""
    a, d = load_aircraft(), load_deck()
    return d.rolling_resistance * a.total_mass * d.gravity


def x_force_gain_from_eq42(base: History, axle: History, window: np.ndarray) -> tuple[float, float]:
    """(x force gained with Eq 42, N; Eq 42's level on the run's tires, 2 mu_a (r_a / w) sum |K_y d|, N), means
    over the window of two runs of the same steady tow."""
    a, d = load_aircraft(), load_deck()
    gained = float(np.mean(np.abs(axle["probe_fx_h"][window])) - np.mean(np.abs(base["probe_fx_h"][window])))
    level = 0.0
    loads = hand_static_loads(a, d.gravity)
    for t in a.tires:
        k = hand_tire_of_type(loads[t.name], t.tire.width, t.tire.radius, t.tire.inflation_pressure,
                              t.tire.rated_pressure, t.tire.tire_type).k
        side = float(np.mean(np.abs(k * axle[f"{t.name}_dy"][window])))  # the elastic side force K_y d, N
        level += 2.0 * AXLE_FRICTION_MU * d.axle_radius / t.tire.width * side
    return gained, level


def _case1(h: History, extras: dict[str, History]) -> list[Check]:
    """Lateral stiffness: force built both ways, two floats, the Fig 23 balance, the x force and Eq 42."""
    fy, fx = h["probe_fy_h"], h["probe_fx_h"]
    psi = np.degrees(h["psi"])
    dl, dr = h["main_left_dy"] * 1e3, h["main_right_dy"] * 1e3
    c = [Check("the scripted claw strokes load the probe both ways, below the RSD limit",
               f"+{fy.max() / 1e3:.1f} / {fy.min() / 1e3:.1f} kN", fy.max() > 5e3 and fy.min() < -5e3
               and np.abs(np.hypot(h["probe_fx"], h["probe_fy"])).max() < RSD_FORCE_LIMIT, "input")]
    for t_float in (60.0, 80.0):
        before, after = value_at(h, "probe_fy_h", t_float - 0.1), value_at(h, "probe_fy_h", t_float + 3.0)
        c.append(Check(f"float at {t_float:.0f} s dissipates the built-up lateral force (the float law, tau 0.5 s)",
                       f"{before / 1e3:.2f} kN -> {after / 1e3:.3f} kN",
                       abs(before) > 5e3 and abs(after) < 0.02 * abs(before), "consistency"))
    s0, s1 = dl[0] + dr[0], value_at(h, "main_left_dy", 2.9) * 1e3 + value_at(h, "main_right_dy", 2.9) * 1e3
    c.append(Check("unequal main tire deflections balance out over the first seconds, as the paper's simulation did "
                   "(Fig 23: d_L -> -d_R; its measurements did not)",
                   f"d_L + d_R = {s0:.2f} mm at 0 s -> {s1:.2f} mm at 2.9 s", abs(s1) < 0.2 * abs(s0)))
    c.append(Check("the heading stays constant under the lateral strokes (castor locked; the test assumed it)",
                   f"{psi.min():.2f} to {psi.max():.2f} deg", np.ptp(psi) < 0.2))
    # The claw is still during the floats (60-66 s, 80-86 s); their transients are reported separately.
    moving = ~(time_window(h, 60.0, 66.0) | time_window(h, 80.0, 86.0))
    ax = extras["axle"]
    level = rolling_level()
    c.append(Check(f"the x probe force is what the tires' rolling resistance holds: within its level mu_rr W = "
                   f"{level / 1e3:.2f} kN (Eq 16, pre-rolling)", f"max |F_x| {np.abs(fx[moving]).max() / 1e3:.2f} kN "
                   f"(float transients {np.abs(fx[~moving]).max() / 1e3:.2f} kN)", np.abs(fx[moving]).max() <= level,
                   "consistency"))
    gain = np.abs(ax["probe_fx_h"][moving]).max() / np.abs(fx[moving]).max() - 1.0
    dfy = np.max(np.abs(ax["probe_fy_h"] - fy)) / np.max(np.abs(fy))
    ddy = max(np.max(np.abs(ax[f"{n}_dy"] - h[f"{n}_dy"])) for n in MAINS) / max(np.max(np.abs(h[f"{n}_dy"]))
                                                                                for n in MAINS)
    c.append(Check(f"Eq 42 (mu_a = {AXLE_FRICTION_MU}) raises the x force and leaves the y force and the main tire "
                   "deflections as they were (the paper: 'no effect on the y component ... and the lateral tire "
                   "deflections')", f"max |F_x| {gain * 100:+.0f} %; F_y changes by {dfy * 100:.2f} %, main "
                   f"deflections by {ddy * 100:.2f} % of their peaks", gain > 0.0 and dfy < 0.01 and ddy < 0.01))
    b = extras["balance"]
    b0 = b["main_left_dy"][0] + b["main_right_dy"][0]
    b1 = b["main_left_dy"][-1] + b["main_right_dy"][-1]
    c.append(Check("Fig 23 demonstration: +6 / -2 mm main deflections with float balance to equal and "
                   "opposite", f"d_L + d_R = {b0 * 1e3:.2f} -> {b1 * 1e3:.3f} mm (d_L = "
                   f"{b['main_left_dy'][-1] * 1e3:.2f} mm, d_R = {b['main_right_dy'][-1] * 1e3:.2f} mm)",
                   abs(b1) < 0.05 * abs(b0)))
    return c


CASE2_STEADY = (8.0, 20.0)
"""s: the steady part of case 2's forward tow (all three runs)."""


def _case2(h: History, extras: dict[str, History]) -> list[Check]:
    """Traversing while yawed, floated and held: the track follows the heading, the x force is the hand
    rolling resistance, the side load comes from how the claw is driven, and Eq 42 acts on it."""
    fy, fx = h["probe_fy_h"], h["probe_fx_h"]
    psi = np.degrees(h["psi"])
    w = time_window(h, *CASE2_STEADY)
    rr = hand_aircraft_tow_force(load_aircraft(), load_deck(), 0.25)
    track = math.degrees(math.atan2(h["y"][w][-1] - h["y"][w][0], h["x"][w][-1] - h["x"][w][0]))
    ratio = math.tan(math.radians(-psi[w].mean()))
    held, mis = extras["held"], extras["misaligned"]
    side = {k: float(np.mean(np.abs(r["probe_fy_h"][w]))) for k, r in (("floated", h), ("held", held),
                                                                        ("misaligned", mis))}
    gains = {}
    for key, base, axle in (("floated", h, extras["axle"]), ("held", held, extras["held_axle"]),
                            ("misaligned", mis, extras["misaligned_axle"])):
        gains[key] = x_force_gain_from_eq42(base, axle, w)
    return [
        Check("floated, the aircraft rolls along its own heading: ground track direction = heading",
              f"track {track:.2f} deg, heading {psi[w].mean():.2f} deg", abs(track - psi[w].mean()) < 0.2),
        Check("floated, the heading holds (the locked aircraft's floated tow is neutral, 3e-5 /s, docs/model.md)",
              f"{psi.min():.2f} to {psi.max():.2f} deg", np.ptp(psi) < 0.2),
        Check("steady probe x force = rolling resistance in steady rolling, mu_rr W + drag",
              f"{fx[w].mean() / 1e3:.3f} kN vs {rr / 1e3:.3f} kN", abs(fx[w].mean() - rr) < 0.01 * rr, "hand"),
        Check("floated: the deck-y force is zero, so F_y,h = F_x,h tan(13 deg) (the float law)",
              f"{fy[w].mean() / 1e3:.3f} kN vs {fx[w].mean() * ratio / 1e3:.3f} kN",
              abs(fy[w].mean() - fx[w].mean() * ratio) < 0.02 * abs(fx[w].mean() * ratio), "consistency"),
        Check("held, the side load is set by how the claw is steered: small along the heading, large 1 deg off it "
              "(the held probe drags the locked tires sideways)",
              f"mean |F_y,h| {side['floated'] / 1e3:.2f} kN floated, {side['held'] / 1e3:.2f} kN along the heading, "
              f"{side['misaligned'] / 1e3:.1f} kN 1 deg off", side["held"] < 0.5 * side["floated"]
              and side["misaligned"] > 10.0 * side["floated"]),
        Check("Eq 42 adds 2 mu_a (r_a / w) sum |F_y| of the tires to the steady x force, so it matters only where "
              "there is side load", ", ".join(f"{k} +{g / 1e3:.3f} kN (level {lv / 1e3:.3f} kN)" for k, (g, lv)
                                               in gains.items()),
              all(abs(g - lv) <= 0.05 * lv + 5.0 for g, lv in gains.values()), "consistency"),
    ]


def _no_force_limiting(h: History) -> Check:
    """The claw never yields at the RSD force limit (the peak probe force, kN, as the value)."""
    return Check("the manoeuvre stays below the RSD force limit",
                 f"peak {np.hypot(h['probe_fx'], h['probe_fy']).max() / 1e3:.1f} kN",
                 not np.any(h["force_limited"] > 0.5))


def peak_breakdown(h: History) -> dict[str, float]:
    """The helicopter-frame lateral force balance at the peak probe force, N: the probe force, the main tires'
    lateral forces, the castor's (through the joint reaction), and the rest, m_H a_y (inertia), by
    difference; with the time of the peak, s, and the main tires' slip angle there, deg."""
    k = int(np.argmax(np.hypot(h["probe_fx"], h["probe_fy"])))
    c, s = math.cos(h["psi"][k]), math.sin(h["psi"][k])
    joint_y = -s * h["joint_fx"][k] + c * h["joint_fy"][k]
    mains = float(sum(h[f"{n}_fy"][k] for n in MAINS))
    probe = float(h["probe_fy_h"][k])
    return {"t": float(h["t"][k]), "probe": probe, "mains": mains, "castor": float(joint_y),
            "inertia": probe + mains + float(joint_y), "slip_deg": math.degrees(float(h["main_left_slip"][k])),
            "castor_deg": math.degrees(float(h["castor"][k]))}


def _case3(h: History, extras: dict[str, History]) -> list[Check]:
    """Yawing to 90 deg: the heading, the castor swinging round, what carries the peak, the claw's limits."""
    psi, gamma = np.degrees(h["psi"]), np.degrees(h["castor"])
    t90 = float(h["t"][np.argmax(np.abs(gamma) > 80.0)]) if np.any(np.abs(gamma) > 80.0) else math.inf
    b = peak_breakdown(h)
    share = {k: -b[k] / b["probe"] for k in ("mains", "castor")}
    return [
        Check("the aircraft yaws to about 90 deg (the claw drives the probe round a quarter circle)",
              f"{psi[0]:.1f} -> {psi[-1]:.2f} deg", abs(psi[-1] - 90.0) < 3.0, "input"),
        Check("the free castor swings round to roll about the main wheels (|castor| -> 90 deg)",
              f"|castor| > 80 deg at {t90:.1f} s, final {gamma[-1]:.1f} deg",
              t90 < 5.0 and abs(abs(gamma[-1]) - 90.0) < 5.0),
        Check("the peak probe force is the main tires dragged sideways before the aircraft's yaw builds, not the "
              "castor", f"at {b['t']:.1f} s: mains {abs(b['mains']) / 1e3:.2f} kN ({share['mains'] * 100:.0f} %, slip "
              f"{b['slip_deg']:+.0f} deg), castor {abs(b['castor']) / 1e3:.2f} kN ({share['castor'] * 100:.0f} %), "
              f"inertia the rest, of {-b['probe'] / 1e3:.1f} kN", share["mains"] > 0.5 and share["castor"] < 0.2),
        Check("the claw stays inside the RSD limits (0.25 m/s fore-aft, 0.10 m/s lateral, y +-1.5 m)",
              f"max |v_x| {np.abs(h['rsd_vx']).max():.3f}, |v_y| {np.abs(h['rsd_vy']).max():.3f} m/s, "
              f"claw y {h['rsd_y'].min():.2f}..{h['rsd_y'].max():.2f} m",
              np.abs(h["rsd_vx"]).max() <= 0.25 + 1e-9 and np.abs(h["rsd_vy"]).max() <= 0.10 + 1e-9
              and np.abs(h["rsd_y"]).max() <= 1.5, "input"),
        _no_force_limiting(h),
    ]


CASE4_APPROACH = (30.0, 52.0)
"""s: case 4's final approach, the last 10 deg of heading, where the small-angle analysis applies."""


def floated_aft_heading_mode() -> float:
    """The heading mode of the free-castor aircraft towed aft at 0.25 m/s with the probe floated, 1/s: the
    largest real eigenvalue of the model's own linearisation that is not the neutral translation."""
    lam = trim(-0.25, castor="free", floated=True).eigenvalues()
    return float(min(lam[np.abs(lam) < 0.5].real))


def _case4(h: History, extras: dict[str, History]) -> list[Check]:
    """Yawing back with float: the heading returns, at the linearisation's rate; the castor flips."""
    psi, gamma = np.degrees(h["psi"]), np.degrees(h["castor"])
    w = time_window(h, 8.0, 52.0)  # towing, past the start-up transient
    ratio = np.abs(h["probe_fy"][w]).max() / max(np.abs(h["probe_fx"][w]).max(), 1.0)
    a = time_window(h, *CASE4_APPROACH)
    rate = float(np.polyfit(h["t"][a], np.log(np.abs(h["psi"][a])), 1)[0])
    mode = floated_aft_heading_mode()
    return [
        Check("the heading returns from 90 deg toward aligned", f"{psi[0]:.1f} -> {psi[-1]:.2f} deg",
              abs(psi[-1]) < 5.0),
        Check("the free castor swings round to trail the aft motion (|castor| -> 180 deg)",
              f"final {gamma[-1]:.1f} deg", abs(abs(gamma[-1]) - 180.0) < 10.0),
        Check("the final approach decays at the heading mode of the floated aft tow of the model's linearisation",
              f"{rate:.4f} /s over {CASE4_APPROACH[0]:.0f}-{CASE4_APPROACH[1]:.0f} s ({np.degrees(h['psi'][a][0]):.1f}"
              f" -> {np.degrees(h['psi'][a][-1]):.1f} deg) vs {mode:.4f} /s", abs(rate - mode) < 0.1 * abs(mode),
              "consistency"),
        Check("float: the probe is pulled fore-aft only (deck-y force ~ 0 while towing; the float law)",
              f"max |F_y,deck| / max |F_x,deck| = {ratio:.3f}", ratio < 0.05, "consistency"),
        _no_force_limiting(h),
    ]


def _case5(h: History, extras: dict[str, History]) -> list[Check]:
    """Rotating the castor by 180 deg: it straightens forward, swings round while backing."""
    psi, gamma = np.degrees(h["psi"]), np.degrees(h["castor"])
    k = int(np.argmax(np.abs(gamma) > 90.0))
    return [
        Check("the castor rotates by 180 deg after the tow is reversed",
              f"{gamma[0]:.1f} -> {np.degrees(value_at(h, 'castor', 11.0)):.2f} (forward) -> "
              f"{gamma[-1]:.2f} deg", abs(abs(gamma[-1]) - 180.0) < 2.0
              and abs(np.degrees(value_at(h, "castor", 11.0))) < 2.0),
        Check("the swing takes place while backing (castor passes 90 deg)",
              f"at {h['t'][k]:.1f} s, {abs(h['rsd_x'][k] - value_at(h, 'rsd_x', 13.0)):.2f} m into the "
              "reversed tow", h["t"][k] > 13.0),
        Check("the heading is undisturbed", f"max |heading| {np.abs(psi).max():.2f} deg", np.abs(psi).max() < 1.0),
    ]


CASE6_TOW_START = 3.0
"""s: when case 6's tow starts."""
CASE6_FIT = (0.4, 1.6)
"""m: the rolled distances over which the relaxation is fitted (past the tow's start-up, before round-off)."""


def main_relaxation(h: History) -> tuple[np.ndarray, np.ndarray]:
    """(s, delta): the distance the main hubs have rolled since the tow started, m (|u| integrated, the mean of
    the two), and the antisymmetric part of their deflections, (d_L - d_R) / 2, m. Both main hubs move
    sideways together (same station), so delta feels no probe force and no common slip: it obeys Eq 27
    (relaxing, length L_u) or the build-up law (L_b = N / K_y) of each tire alone."""
    c, s = np.cos(h["psi"]), np.sin(h["psi"])
    u = c * h["vx"] + s * h["vy"]
    y_main = load_aircraft().tires[0].position[1]
    u_left, u_right = u - h["yaw_rate"] * y_main, u + h["yaw_rate"] * y_main
    dt = np.diff(h["t"], prepend=h["t"][0])
    rolled = np.cumsum(0.5 * (np.abs(u_left) + np.abs(u_right)) * dt)
    rolled = rolled - rolled[row_at(h, CASE6_TOW_START)]
    return rolled, 0.5 * (h["main_left_dy"] - h["main_right_dy"])


def _case6(h: History, extras: dict[str, History]) -> list[Check]:
    """Traversing with deflected tires and a tail probe: the probes take the load, rolling relaxes it."""
    psi = np.degrees(h["psi"])
    rest = row_at(h, 2.9)
    d0, d_rest = (_deflections_mm(h, row) for row in (0, rest))
    tires = sum(h[f"{n}_fy"][rest] for n in TIRES)
    probes = h["probe_fy"][rest] + h["tail_probe_fy"][rest]
    # still settling at 2.9 s: m a_y from the history's velocities (central difference over the 0.1 s rows)
    a_y = (h["vy"][rest + 1] - h["vy"][rest - 1]) / (h["t"][rest + 1] - h["t"][rest - 1])
    inertia = load_aircraft().total_mass * a_y
    rolled, delta = main_relaxation(h)
    sel = (rolled >= CASE6_FIT[0]) & (rolled <= CASE6_FIT[1]) & (h["t"] > CASE6_TOW_START)
    length = -1.0 / float(np.polyfit(rolled[sel], np.log(np.abs(delta[sel])), 1)[0])
    lu, lb = main_tire_lengths()
    k2 = int(np.argmax(rolled >= 2.0))
    return [
        Check("at rest the probe and tail probe take up the deflected tires' net side force (the lateral force "
              "balance, with the aircraft's m a_y as it settles)",
              f"tires {tires / 1e3:+.3f} kN, probe {h['probe_fy'][rest] / 1e3:+.3f} kN, tail probe "
              f"{h['tail_probe_fy'][rest] / 1e3:+.3f} kN, m a_y {inertia / 1e3:+.3f} kN; deflections {_mm(d0)} -> "
              f"{_mm(d_rest)} mm", abs(tires + probes - inertia) < 0.02 * abs(h["tail_probe_fy"][rest])
              and abs(h["tail_probe_fy"][rest]) > 100.0, "consistency"),
        Check("rolling relaxes the main tires' antisymmetric deflection (d_L - d_R) / 2, on which no probe acts, "
              "with the distance rolled: exp(-x / L), L between Eq 27's L_u (both relaxing) and the build-up "
              "length L_b = L_y + L_h", f"L = {length:.3f} m over {CASE6_FIT[0]}-{CASE6_FIT[1]} m rolled (L_u = "
              f"{lu:.3f} m, L_b = {lb:.3f} m); after 2 m {delta[k2] / delta[row_at(h, CASE6_TOW_START)]:.4f} of its "
              f"start (exp(-2 / L_u) = {math.exp(-2.0 / lu):.4f})", 0.98 * lu <= length <= 1.02 * lb),
        Check("the tail probe keeps the aircraft on the track", f"max |heading| {np.abs(psi).max():.2f} deg, "
              f"max |y| {np.abs(h['y']).max() * 1e3:.1f} mm", np.abs(psi).max() < 0.5),
    ]


_CASE_CHECKS: dict[int, Callable[[History, dict[str, History]], list[Check]]] = {
    1: _case1, 2: _case2, 3: _case3, 4: _case4, 5: _case5, 6: _case6,
}


def case_checks(n: int, h: History, extras: dict[str, History]) -> list[Check]:
    """The behaviour the paper describes for case n, evaluated on its full run (`extras`: the other runs of
    cases 1 and 2, see cases.simulate_case)."""
    return _CASE_CHECKS[n](h, extras)
