"""Top-down renderer: frame shape and type, content, headless operation, panel text from the plant."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("pygame")

from heliman_env.model import Plant, load_aircraft, load_deck
from heliman_env.view import draw
from heliman_env.view.render import TopDownRenderer
from tests import ROOT


@pytest.fixture(scope="module")
def aircraft_deck():
    return load_aircraft("sh60b"), load_deck("frigate")


@pytest.fixture(scope="module")
def plant(aircraft_deck) -> Plant:
    """Two envs at different poses, moved a little by the RSD."""
    p = Plant(*aircraft_deck, num_envs=2)
    p.reset(1, x=2.0, y=-0.6, heading=math.radians(20.0), castor_angle=math.radians(40.0))
    p.set_rsd_velocity(0.2, 0.05)
    p.step(50)
    return p


@pytest.fixture(scope="module")
def renderer(aircraft_deck) -> TopDownRenderer:
    return TopDownRenderer(*aircraft_deck)


def test_frames_have_the_frame_shape_and_dtype(plant, renderer):
    for i in range(plant.num_envs):
        frame = renderer.draw(plant, i)
        assert frame.shape == (600, 800, 3)
        assert frame.dtype == np.uint8
        assert frame.flags["C_CONTIGUOUS"]


def test_frames_differ_between_poses(plant, renderer):
    f0, f1 = renderer.draw(plant, 0), renderer.draw(plant, 1)
    changed = np.any(f0 != f1, axis=2)
    assert changed.mean() > 0.005, "two different poses should change more than 0.5 % of the pixels"
    assert not np.array_equal(f0, renderer.draw(plant, 0, extra_lines=["reward +1.0"]))
    assert np.array_equal(f0, renderer.draw(plant, 0)), "drawing is deterministic (cached background reused)"


def test_frame_is_not_blank(plant, renderer):
    frame = renderer.draw(plant, 0)
    assert frame.std() > 20.0
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_claw_and_stow_target_drawn_where_the_plant_says(plant, renderer):
    frame = renderer.draw(plant, 1)
    view = renderer._overview  # the fixed main view starts at pixel (0, 0)
    cx, cy = view.pt(*plant.claw_position[1])
    patch = frame[cy - 8 : cy + 9, cx - 8 : cx + 9].reshape(-1, 3)
    assert np.any(np.all(patch == draw.CLAW, axis=1)), "claw marker at the plant's claw position"
    assert np.any(np.all(frame.reshape(-1, 3) == draw.STOW, axis=1)), "stow target outline"


def test_panel_reports_castor_mode_float_and_probe_force(aircraft_deck, renderer):
    p = Plant(*aircraft_deck, num_envs=3)
    p.reset(0, castor_angle=0.0, castor_mode=1)  # at the lock angle: engaged at once
    p.reset(1, castor_angle=math.radians(30.0), castor_mode=1)  # selected, not yet reached: armed
    p.reset(2, castor_angle=math.radians(30.0), castor_mode=0)
    p.set_float(True, env_ids=2)
    p.set_probe_force(3000.0, -4000.0, env_ids=2)
    p.step(1)

    def text(i: int) -> str:
        return "\n".join(line for block in renderer._text_blocks(p, i, ["extra line"]) for line, _ in block)

    assert "locked at 0 deg" in text(0)
    assert "armed (lock 0 deg)" in text(1)
    t2 = text(2)
    assert "free" in t2 and "float     on" in t2 and "extra line" in t2
    assert f"{math.hypot(*p.probe_force[2]) * 1e-3:8.2f} kN" in t2
    for name in p.tire_names:
        assert name in t2


def test_follow_view_and_other_sizes(plant, aircraft_deck, renderer):
    follow = TopDownRenderer(*aircraft_deck, width=640, height=480, follow=True)
    frame = follow.draw(plant, 1, extra_lines=["a", "b"])
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
    small = TopDownRenderer(*aircraft_deck, width=640, height=480).draw(plant, 1)
    assert not np.array_equal(frame, small)
    plain = TopDownRenderer(*aircraft_deck, inset=False).draw(plant, 1)
    assert not np.array_equal(plain, renderer.draw(plant, 1))


def test_bad_arguments(plant, aircraft_deck, renderer):
    with pytest.raises(IndexError):
        renderer.draw(plant, 2)
    with pytest.raises(ValueError, match="render_mode"):
        TopDownRenderer(*aircraft_deck, render_mode="ansi")


def test_dummy_driver_is_set_for_rgb_array(aircraft_deck, monkeypatch):
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    TopDownRenderer(*aircraft_deck, render_mode="human")
    assert "SDL_VIDEODRIVER" not in os.environ, "human mode must not force the dummy driver"
    TopDownRenderer(*aircraft_deck)
    assert os.environ["SDL_VIDEODRIVER"] == "dummy"


def test_runs_headless_with_the_dummy_driver(tmp_path):
    """A fresh process without a display: draw, show in the (dummy) window, close, save an example."""
    script = textwrap.dedent(f"""
        import numpy as np
        from heliman_env.model import Plant, load_aircraft, load_deck
        from heliman_env.view.render import TopDownRenderer, _example
        a, d = load_aircraft("sh60b"), load_deck("frigate")
        p = Plant(a, d, num_envs=2)
        p.set_rsd_velocity(0.2, 0.05)
        p.step(50)
        r = TopDownRenderer(a, d)
        f = r.draw(p, 1)
        assert f.shape == (600, 800, 3) and f.dtype == np.uint8
        r.show(f)
        r.show(r.draw(p, 0))
        r.close()
        _example({str(tmp_path / "example.png")!r})
        print("ok")
    """)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["SDL_VIDEODRIVER"] = "dummy"
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")
    assert (tmp_path / "example.png").stat().st_size > 10_000


@pytest.mark.parametrize(("size", "follow"), [((800, 600), False), ((640, 480), False), ((800, 600), True),
                                              ((640, 480), True)])
def test_the_hud_text_fits_the_frame_at_the_default_sizes(aircraft_deck, plant, size, follow):
    """800x600: the env's rgb_array and the human window; 640x480: heliman simulate's animation. Every
    line of the text panel lies whole inside the panel's text area (none cut), the panel does not run under
    the inset, and every label (keys, scale bars, deck names) lies inside the frame without overlapping
    another."""
    r = TopDownRenderer(*aircraft_deck, *size, follow=follow)
    extra = ["default: ppo:agents/pretrained/traverse-residual-fore-aft", "env 1"]
    blocks = r._text_blocks(plant, 1, extra)
    placed = r.text_layout(blocks)
    assert [t for _, t, _, _ in placed][:2] == [blocks[0][0][0], blocks[0][1][0]]
    frame = pygame_rect(0, 0, *size)
    for rect, text, _, font in placed:
        assert r.text_rect.contains(rect), (text, rect, r.text_rect)
        assert rect.w == font.size(text)[0], f"{text!r} cut"  # drawn whole
        assert not (r.inset and rect.colliderect(r.inset_rect)), text
    wrapped = "".join(t.strip() for _, t, _, _ in placed if t.strip().startswith(("default", "pretrained",
                                                                                     "traverse", "ppo")))
    assert "traverse-residual-fore-aft" in wrapped  # a long free-text line is wrapped, not cut
    lines = [t for b in blocks[:2] for t, _ in b]
    assert [t for _, t, _, _ in placed][: len(lines)] == lines  # every table line is there
    r.draw(plant, 1, extra)
    assert r.label_boxes
    for box in r.label_boxes:
        assert frame.contains(box), box
        assert r.main_rect.contains(box) or r.inset_rect.contains(box), box
    keys = [b for b in r.label_boxes if r.main_rect.contains(b) and b.bottom > r.main_rect.h - 60]
    for a in keys:
        assert sum(a.colliderect(b) for b in keys) == 1, a  # key labels do not overlap each other


@pytest.mark.parametrize("size", [(800, 600), (640, 480)])
def test_scene_names_show_once_and_clear_of_the_legend_strip(aircraft_deck, plant, size):
    """The fixed layout (the env's frames, heliman simulate's animation): each deck name is drawn once, none
    is also a legend key (the RSD travel box and the stow outline are named by the legend), and none lies
    under the legend strip ("hangar face" at the face's port end)."""
    r = TopDownRenderer(*aircraft_deck, *size)
    r.draw(plant, 0)
    names = [name for name, _ in r.scene_labels]
    assert len(names) == len(set(names)) and "hangar face" in names
    assert not set(names) & {name for name, _, _ in r.LEGEND}, names
    for name, box in r.scene_labels:
        assert not box.colliderect(r.legend_strip), (name, box, r.legend_strip)
        assert pygame_rect(0, 0, *r.main_rect.size).contains(box), (name, box)


def pygame_rect(*args):
    import pygame

    return pygame.Rect(*args)


def test_angles_are_wrapped_for_display(aircraft_deck):
    p = Plant(*aircraft_deck, num_envs=1)
    p.reset(0, heading=math.radians(-190.0), castor_angle=math.radians(-360.0))
    text = [t for block in TopDownRenderer(*aircraft_deck)._text_blocks(p, 0, []) for t, _ in block]
    assert any(t.startswith("heading") and t.endswith("170.00 deg") for t in text), text
    assert any(t.startswith("castor") and " 0.00 deg" in t and "-360" not in t for t in text), text
    assert draw.wrap_degrees(math.radians(540.0)) == pytest.approx(-180.0)
