"""history.png: the castor angle wrapped to [-180, 180) deg as the animation's panel shows it (a full turn
reads 0, trailing; no line across the plot at a wrap), and the ground track over the deck and hangar."""

from __future__ import annotations

import math

import numpy as np

from heliman_env.model import load_deck
from heliman_env.view import draw
from heliman_env.view.plots import _wrapped_series, plot_history


def test_the_castor_angle_wraps_as_in_the_animation():
    t = np.linspace(0.0, 10.0, 11)
    castor = np.radians(np.linspace(60.0, -360.0, 11))  # a castor swinging round a full turn to trailing
    tt, deg = _wrapped_series(t, castor)
    finite = deg[np.isfinite(deg)]
    assert finite.min() >= -180.0 and finite.max() < 180.0
    assert deg[-1] == 0.0 == draw.wrap_degrees(castor[-1])  # the panel's reading, 0 = trailing
    assert np.isnan(deg).sum() == 1 and np.isnan(tt).sum() == 1  # one wrap, one break in the line
    assert np.all(np.abs(np.diff(finite[: np.flatnonzero(np.isnan(deg))[0]])) < 180.0)
    np.testing.assert_allclose([draw.wrap_degrees(a) for a in castor], deg[np.isfinite(deg)], atol=1e-9)


def test_the_ground_track_draws_the_deck_and_hangar(tmp_path, monkeypatch):
    import matplotlib.axes

    n = 20
    names = ("main_left", "main_right", "tail_left", "tail_right")
    h = {k: np.zeros(n) for k in ("t", "rsd_x", "rsd_y", "probe_fx_h", "probe_fy_h", "psi", "x", "y")}
    h["t"] = np.arange(n) * 0.5
    h["castor"] = np.full(n, math.radians(-360.0))
    h.update({f"{k}_{q}": np.zeros(n) for k in names for q in ("dy", "fy")})
    labels = []
    plot = matplotlib.axes.Axes.plot

    def spy(self, *args, **kw):
        labels.append(kw.get("label"))
        return plot(self, *args, **kw)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    plot_history(h, names, tmp_path / "history.png", deck=load_deck("frigate"))
    assert (tmp_path / "history.png").stat().st_size > 10_000
    assert {"deck edge", "hangar walls", "RSD travel", "c.m.", "claw", "castor angle (0 = trailing)"} <= set(labels)
