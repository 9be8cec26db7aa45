"""Time-history plots in the style of the paper's Figs 19-25 (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_file


def _wrapped_series(t: np.ndarray, angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(time, wrapped degrees) with a NaN inserted at each wrap (see wrapped_degrees)."""
    deg = (np.degrees(np.asarray(angle, dtype=float)) + 180.0) % 360.0 - 180.0
    if len(deg) < 2:
        return np.asarray(t, dtype=float), deg
    jumps = np.flatnonzero(np.abs(np.diff(deg)) > 180.0) + 1
    return np.insert(np.asarray(t, dtype=float), jumps, np.nan), np.insert(deg, jumps, np.nan)


def _deck_outline(ax, deck) -> None:
    """The deck edges and the hangar (face either side of the door, side and back walls) as the clearance
    sees them (model/geometry.py), the track and the RSD travel box, in the deck frame."""
    from ..model.geometry import OFF_DECK_OBSTACLES, obstacle_segments

    segments = obstacle_segments(deck)
    for k, (x0, y0, x1, y1) in enumerate(segments):
        edge = k < OFF_DECK_OBSTACLES
        ax.plot([x0, x1], [y0, y1], color="0.45" if edge else "0.15", lw=1.0 if edge else 2.0,
                label=("deck edge" if k == 0 else "hangar walls" if k == OFF_DECK_OBSTACLES else None))
    tx, ty = deck.rsd_travel_x, deck.rsd_travel_y
    ax.plot([tx[0], tx[1], tx[1], tx[0], tx[0]], [ty[0], ty[0], ty[1], ty[1], ty[0]], ":", color="tab:cyan",
            lw=1.0, label="RSD travel")
    ax.axhline(0.0, color="goldenrod", lw=0.6, alpha=0.6)
    ax.annotate("hangar face", (deck.hangar_door_x, deck.deck_y[1]), xytext=(-4, -4), textcoords="offset points",
                ha="right", va="top", fontsize=8, color="0.3")


def plot_history(history: dict[str, np.ndarray], tire_names: tuple[str, ...], path: Path, title: str = "",
                 deck=None) -> None:
    """One figure of stacked panels: RSD claw position, probe force (helicopter frame), main and tail tire
    lateral deflections, heading and castor angle (wrapped to [-180, 180) deg, 0 = trailing, as in the
    animation), ground track of the c.m. (over the deck and hangar outline when `deck` is given)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = history["t"]
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), constrained_layout=True)
    ax = axes[0, 0]
    ax.plot(t, history["rsd_x"], label="claw x")
    ax.plot(t, history["rsd_y"], label="claw y")
    ax.set(xlabel="time (s)", ylabel="RSD claw position (m)", title="RSD claw (Fig 19)")
    ax.legend()
    ax = axes[0, 1]
    ax.plot(t, history["probe_fx_h"] / 1e3, label="x (helicopter)")
    ax.plot(t, history["probe_fy_h"] / 1e3, label="y (helicopter)")
    ax.set(xlabel="time (s)", ylabel="probe force (kN)", title="Probe force, helicopter frame (Figs 20, 21)")
    ax.legend()
    ax = axes[1, 0]
    for name in tire_names:
        ax.plot(t, history[f"{name}_dy"] * 1e3, label=name)
    ax.set(xlabel="time (s)", ylabel="lateral deflection (mm)", title="Tire lateral deflections (Figs 22, 23)")
    ax.legend()
    ax = axes[1, 1]
    ax.plot(*_wrapped_series(t, history["psi"]), label="heading")
    ax.plot(*_wrapped_series(t, history["castor"]), label="castor angle (0 = trailing)")
    ax.set(xlabel="time (s)", ylabel="angle (deg), wrapped to [-180, 180)", title="Heading and castor angle",
           ylim=(-185, 185), yticks=np.arange(-180, 181, 90))
    ax.legend()
    ax = axes[2, 0]
    for name in tire_names:
        ax.plot(t, history[f"{name}_fy"] / 1e3, label=name)
    ax.set(xlabel="time (s)", ylabel="lateral force (kN)", title="Tire lateral forces")
    ax.legend()
    ax = axes[2, 1]
    if deck is not None:
        _deck_outline(ax, deck)
    ax.plot(history["x"], history["y"], label="c.m.")
    ax.plot(history["rsd_x"], history["rsd_y"], "--", label="claw")
    ax.set(xlabel="deck x (m)", ylabel="deck y (m)", title="Ground track")
    ax.axis("equal")
    ax.legend(fontsize=8, loc="lower left" if deck is not None else "best")
    for a in axes.flat:
        a.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)


def plot_paper_figures(history: dict[str, np.ndarray], tire_names: tuple[str, ...], path: Path, title: str = "",
                       overlay: dict[str, np.ndarray] | None = None, overlay_label: str = "",
                       extra: tuple[str, str, float] | None = None) -> None:
    """The quantities the paper plots for its full-scale cases (Figs 19-25), one panel each: RSD claw
    position (Fig 19), probe force in the helicopter frame, y (Fig 20) and x (Figs 21, 25), main tire
    lateral deflections (Figs 22, 23; tail tires dotted), heading and castor angle.

    overlay: a second history (e.g. the same case with the axle friction of Eq 42) drawn dashed on the probe
    force panels; extra: (column, axis label, scale) of a further panel (e.g. the tail probe force)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = history["t"]
    rows = 4 if extra else 3
    fig, axes = plt.subplots(rows, 2, figsize=(12, 2.9 * rows + 0.6), constrained_layout=True)
    ax = axes[0, 0]
    ax.plot(t, history["rsd_y"], label="claw y")
    ax.plot(t, history["rsd_x"], label="claw x", alpha=0.6)
    ax.set(xlabel="time (s)", ylabel="claw position, deck (m)", title="RSD claw position (Fig 19)")
    for col, ax, fig_no in (("probe_fy_h", axes[0, 1], "Fig 20"), ("probe_fx_h", axes[1, 0], "Figs 21, 25")):
        ax.plot(t, history[col] / 1e3, label="model")
        if overlay is not None:
            ax.plot(overlay["t"], overlay[col] / 1e3, "--", label=overlay_label)
        axis = col[-3]
        ax.set(xlabel="time (s)", ylabel=f"probe force {axis}, helicopter (kN)",
               title=f"Probe force, helicopter {axis} ({fig_no})")
    ax = axes[1, 1]
    for name in tire_names:
        style = ":" if name.startswith("tail") else "-"
        ax.plot(t, history[f"{name}_dy"] * 1e3, style, label=name)
    ax.set(xlabel="time (s)", ylabel="lateral deflection (mm)", title="Tire lateral deflections (Figs 22, 23)")
    ax = axes[2, 0]
    ax.plot(t, np.degrees(history["psi"]), label="heading")
    ax.set(xlabel="time (s)", ylabel="heading (deg)", title="Heading (+ to port)")
    ax = axes[2, 1]
    ax.plot(t, np.degrees(history["castor"]), label="castor angle")
    ax.set(xlabel="time (s)", ylabel="castor angle (deg)", title="Castor angle relative to the helicopter")
    if extra:
        column, label, scale = extra
        ax = axes[3, 0]
        ax.plot(t, history[column] * scale, label=column)
        ax.set(xlabel="time (s)", ylabel=label, title=label)
        ax = axes[3, 1]
        ax.plot(history["x"], history["y"], label="c.m.")
        ax.plot(history["rsd_x"], history["rsd_y"], "--", label="claw")
        ax.set(xlabel="deck x (m)", ylabel="deck y (m)", title="Ground track")
        ax.axis("equal")
    for a in axes.flat:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format="png", dpi=80)
    plt.close(fig)
