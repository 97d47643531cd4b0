"""The window's error view (key E), driven under the suite's Xvfb like tests/test_window.py: each
map the window shows equals the headless error map of the same scene (`render --error ...`, or the `error_map`
and `heatmap` it calls) within 2/255 outside each panel's legend strip, E cycles off → truth → phong →
reference → off, the reference says "computing…" until its map is ready, the legend holds the colour bar, and the
comparison view shows one map per mode panel. The expected maps come from the headless command and scene text
written here, never from the window's code; only the legend's height (which rows to leave out) is taken from it.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from shading_lab.palette import SHEET, colour_scale
from shading_lab.window.error_layer import LEGEND_HEIGHT
from support.window import TOLERANCE, Rects, scene_text, shading_lab_command, write

SIZE = (200, 150)
SCENE = scene_text(size=SIZE, mode="gouraud", subdivisions=1, p=30.0)


def _cli_maps(tmp_path: Path, text: str, target: str, modes: str, count: int) -> list[np.ndarray]:
    """`render --error TARGET --mode MODES -o sheet.png`, cut into its maps (side by side, 4 pixels apart)."""
    from PIL import Image

    scene = write(tmp_path / f"cli-{target}-{count}.toml", text)
    out = tmp_path / f"cli-{target}-{count}.png"
    proc = subprocess.run(shading_lab_command() + ["render", str(scene), "--error", target, "--mode", modes, "-o", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    sheet = np.asarray(Image.open(out).convert("RGB"))
    w, h = (int(v) for v in re.search(r"size = \[(\d+), (\d+)\]", text).groups())
    return [sheet[:h, i * (w + 4):i * (w + 4) + w] for i in range(count)]


def _headless_map(egl_renderer, tmp_path: Path, text: str, mode: str, target: str) -> np.ndarray:
    from shading_lab.errorview.errormap import error_map
    from shading_lab.errorview.heatmap import heatmap
    from shading_lab.draw_list import prepare
    from shading_lab.scene import load_scene

    draw_list = prepare(load_scene(write(tmp_path / f"headless-{mode}-{target}.toml", text)), mode=mode)
    return heatmap(error_map(egl_renderer, draw_list, target))


def _map_part(image: np.ndarray) -> np.ndarray:
    """The rows of a panel above its legend strip."""
    return image[:image.shape[0] - LEGEND_HEIGHT]


def _wait_map(w, expected: list[np.ndarray], grid: tuple[int, int], what: str, max_bad: int = 0) -> np.ndarray:
    """Poll screenshots until every panel's map part matches its expected map (at most `max_bad` pixels over
    TOLERANCE in each); the screenshot."""
    columns, rows = grid

    def panels(shot: np.ndarray) -> list[np.ndarray]:
        ph, pw = shot.shape[0] // rows, shot.shape[1] // columns
        return [shot[(i // columns) * ph:(i // columns + 1) * ph, (i % columns) * pw:(i % columns + 1) * pw]
                for i in range(len(expected))]

    def bad(shot: np.ndarray) -> list[int]:
        out = []
        for got, want in zip(panels(shot), expected):
            diff = np.abs(_map_part(got).astype(int) - _map_part(want)).max(axis=2) if got.shape == want.shape \
                else np.full(1, 255)
            out.append(int((diff > TOLERANCE).sum()))
        return out

    def matches():
        shot = w.shot()
        return [shot] if max(bad(shot)) <= max_bad else None

    try:
        return w.wait_for(matches, what, timeout=20)[0]
    except pytest.fail.Exception:
        shot = w.shot()
        full = np.concatenate([np.concatenate(expected[r * columns:(r + 1) * columns], axis=1)
                               for r in range(rows)], axis=0)
        w.fail_image(shot, full, f"{what} (pixels over {TOLERANCE} per panel: {bad(shot)})")


def _title_figure(title: str, name: str) -> float:
    return float(re.search(rf"{name} ([0-9.]+)", title).group(1))


def _legend_has_bar_and_text(shot: np.ndarray) -> None:
    legend = shot[-LEGEND_HEIGHT:]
    scale = colour_scale().astype(int)
    for colour in (scale[0], scale[len(scale) // 2], scale[-1]):
        assert (np.abs(legend.astype(int) - colour).max(axis=2) <= TOLERANCE).any(), f"bar colour {colour} missing"
    assert (np.abs(legend.astype(int) - SHEET).max(axis=2) <= TOLERANCE).mean() > 0.3, "no legend sheet"
    assert (legend.min(axis=2) > 200).sum() > 30, "no text in the legend"


@pytest.mark.window
def test_e_cycles_the_error_view_and_each_map_is_the_headless_one(launch, headless, egl_renderer, tmp_path) -> None:
    truth, phong = (_cli_maps(tmp_path, SCENE, target, "gouraud", 1)[0] for target in ("truth", "phong"))
    reference = _headless_map(egl_renderer, tmp_path, SCENE, "gouraud", "reference")
    assert max(np.abs(a.astype(int) - b).max() for a, b in ((truth, phong), (phong, reference))) > 40

    w = launch(str(write(tmp_path / "scene.toml", SCENE)))
    before = headless(SCENE)
    w.wait_image(before, "the image before E: the headless render")
    w.key("e")
    # The window's truth is the GPU's float32 ray cast, the command's truth.py's float64: a few rim pixels may
    # fall on the other side of the silhouette.
    shot = _wait_map(w, [truth], (1, 1), "E: gouraud against the exact surface", max_bad=12)
    assert "gouraud vs truth: RMSE" in w.title()
    _legend_has_bar_and_text(shot)

    w.key("e")
    _wait_map(w, [phong], (1, 1), "E again: gouraud against per-pixel Phong")
    title = w.wait_for(lambda: "vs phong: RMSE" in w.title() and w.title(), "the title's figures against Phong")
    phong_figures = _phong_figures(egl_renderer, tmp_path)
    # The title rounds to 2 decimals (0.005); the live map is held to the headless one within 1e-3 elsewhere.
    assert _title_figure(title, "RMSE") == pytest.approx(phong_figures.rmse_8bit, abs=0.006)
    assert _title_figure(title, "max") == pytest.approx(phong_figures.max_8bit, abs=0.006)

    w.key("e")
    w.wait_for(lambda: "vs reference" in w.title(), "E a third time: against the reference")
    _wait_map(w, [reference], (1, 1), "the reference map, once computed")
    assert "computing" not in w.title() and "vs reference: RMSE" in w.title()

    w.key("e")
    w.wait_image(before, "E a fourth time: the image again")
    assert " vs " not in w.title()
    assert w.quit() == 0


@pytest.mark.window
@pytest.mark.parametrize("size, ui_scale", [((720, 400), None), ((1100, 500), 2)])
def test_with_the_panel_open_the_hud_shows_the_figures_above_the_legend(launch, tmp_path, size, ui_scale) -> None:
    """The panel covers the left of the legend strip, so the HUD takes the figures (one more part of it, wrapped
    between the numbers) and moves up off the strip, also off the taller strip of --ui-scale 2; without the error
    view it sits at the bottom."""
    legend = LEGEND_HEIGHT * (ui_scale or 1)
    rects = Rects(tmp_path / "rects.json")
    args = () if ui_scale is None else ("--ui-scale", str(ui_scale))
    w = launch(str(write(tmp_path / "scene.toml", scene_text(size=size, mode="gouraud", subdivisions=1))), *args,
               panel=True, rects=rects)
    w.wait_for(lambda: "hud" in rects.get(), "the HUD's rectangle")
    plain = rects.get()["hud"]
    assert plain[3] > size[1] - legend
    w.key("e")
    w.wait_for(lambda: "gouraud vs truth: RMSE" in w.title(), "E: the figures in the title")
    # The frame E is pressed in lifts the HUD; the figures join it a frame later (the HUD is built first).
    hud = w.wait_for(lambda: (h := rects.get().get("hud")) and h[3] <= size[1] - legend
                     and h[3] - h[1] > plain[3] - plain[1] and h, "the HUD, lifted above the legend, with the figures")
    assert hud[0] >= rects.get()["panel"][2], "the HUD under the panel"
    w.key("e", "e", "e")
    w.wait_for(lambda: " vs " not in w.title() and rects.get().get("hud", (0, 0, 0, 0))[3] > size[1] - legend,
               "E off: the HUD back at the bottom")
    assert w.quit() == 0


def _phong_figures(egl_renderer, tmp_path: Path):
    from shading_lab.errorview.errormap import error_map
    from shading_lab.draw_list import prepare
    from shading_lab.scene import load_scene

    draw_list = prepare(load_scene(write(tmp_path / "figures.toml", SCENE)), mode="gouraud")
    return error_map(egl_renderer, draw_list, "phong").figures


@pytest.mark.window
def test_comparison_view_shows_one_map_per_mode(launch, egl_renderer, tmp_path) -> None:
    """One map per mode panel, against Phong (the command's `--mode all` sheet) and then against the reference,
    which is computed panel after panel off the GL thread while the window says so."""
    names = ("ambient", "flat", "gouraud", "phong")
    size = (280, 210)  # with 5120 triangles, so the four reference maps take a while (about 0.6 s when idle)
    small = scene_text(size=(size[0] // 2, size[1] // 2), subdivisions=4, p=30.0)
    expected = _cli_maps(tmp_path, small, "phong", "all", len(names))
    w = launch(str(write(tmp_path / "scene.toml", scene_text(size=size, subdivisions=4, p=30.0))))
    w.key("c", "e", "e")
    _wait_map(w, expected, (2, 2), "C, E, E: each mode's map against Phong in its panel")
    title = w.title()
    assert all(f"{name} vs phong: RMSE" in title for name in names), title

    w.key("e")
    w.wait_for(lambda: "computing…" in w.title(), "E: 'computing…' while the reference maps are computed")
    references = [_headless_map(egl_renderer, tmp_path, small, name, "reference") for name in names]
    _wait_map(w, references, (2, 2), "each mode's map against the reference, once computed")
    w.wait_for(lambda: all(f"{name} vs reference: RMSE" in w.title() for name in names),
               "every panel's figures against the reference")
    assert "computing" not in w.title()
    assert w.quit() == 0


def _ink_rows(image: np.ndarray) -> int:
    """Rows from the highest to the lowest of the text's ink (pixels brighter than 200 in every channel)."""
    rows = np.flatnonzero((image.min(axis=2) > 200).any(axis=1))
    return int(rows[-1] - rows[0] + 1) if len(rows) else 0


def _bar_rows(image: np.ndarray) -> int:
    """Rows holding the colour bar: saturated colours (the sheet and the text are grey) over half the width."""
    spread = image.max(axis=2).astype(int) - image.min(axis=2)
    return int(((spread > 40).mean(axis=1) > 0.5).sum())


def _sheet_rows(shot: np.ndarray) -> int:
    """The legend strip's height in a screenshot: the bottom rows whose first two pixels (the legend's margin; the
    map's background above it) are the sheet's colour."""
    sheet = (np.abs(shot[:, :2].astype(int) - SHEET).max(axis=2) <= TOLERANCE).all(axis=1)
    above = np.flatnonzero(~sheet[::-1])
    return int(above[0]) if len(above) else len(sheet)


def test_the_legend_grows_with_the_ui_scale() -> None:
    """At UI scale 2 the legend is twice as tall, its numbers' text and its colour bar with it (measured in its
    pixels); at scale 1 it is LEGEND_HEIGHT rows, as before."""
    from shading_lab.window.error_layer import legend_image, legend_sizes

    line = "gouraud vs phong: RMSE 1.23  max 4.56  silhouette 78 px"
    one, two = (legend_image(300 * k, legend_sizes(k).height, line, 24.0, k) for k in (1, 2))
    assert one.shape[0] == LEGEND_HEIGHT and two.shape[0] == 2 * LEGEND_HEIGHT
    text_one, text_two = _ink_rows(one[:LEGEND_HEIGHT // 2]), _ink_rows(two[:LEGEND_HEIGHT])
    assert text_one >= 6 and abs(text_two - 2 * text_one) <= 2, (text_one, text_two)
    assert _bar_rows(one) >= 5 and _bar_rows(two) == 2 * _bar_rows(one)
    assert (one[:, :2] == SHEET).all() and (two[:, :4] == SHEET).all(), "the margin did not scale"


@pytest.mark.window
def test_the_legend_in_the_window_follows_the_ui_scale(launch, tmp_path) -> None:
    """--ui-scale 2: the legend strip is 2 x LEGEND_HEIGHT rows of the screenshot, the map above it still the
    headless one; `-` four times (scale 1) brings it to LEGEND_HEIGHT."""
    size = (320, 240)
    text = scene_text(size=size, mode="gouraud", subdivisions=1, p=30.0)
    (truth,) = _cli_maps(tmp_path, text, "truth", "gouraud", 1)
    w = launch(str(write(tmp_path / "scene.toml", text)), "--ui-scale", "2")
    w.key("e")
    tall = 2 * LEGEND_HEIGHT
    w.wait_for(lambda: "gouraud vs truth: RMSE" in w.title() and _sheet_rows(w.shot()) == tall,
               f"E at --ui-scale 2: a legend strip of {tall} rows")
    shot = w.shot()
    legend = shot[-tall:]
    assert _ink_rows(legend[:tall // 2]) >= 12 and _bar_rows(legend) >= 12
    above = np.abs(shot[:-tall].astype(int) - truth[:-tall]).max(axis=2)
    assert (above > TOLERANCE).sum() <= 12, "the map above the taller legend is not the headless map"
    w.key("minus", "minus", "minus", "minus")
    w.wait_for(lambda: _sheet_rows(w.shot()) == LEGEND_HEIGHT, f"- four times: a legend of {LEGEND_HEIGHT} rows")
    assert w.quit() == 0


_AFTER_SCREEN_SCRIPT = """
import sys, time
from dataclasses import replace
from pathlib import Path

import numpy as np

from shading_lab.gpu.target import RenderTarget
from shading_lab.paths import SHADER_DIR
from shading_lab.window.app import View
from shading_lab.window.panels import panels

scene, out = Path(sys.argv[1]), Path(sys.argv[2])
view = View(scene, size=(240, 180), shader_dir=SHADER_DIR, out_dir=out, vsync=False)
view.gui = None
view.session.state = replace(view.session.state, error="reference")
view.draw()
deadline = time.monotonic() + 60
while not view.error_layer.poll() and time.monotonic() < deadline:
    time.sleep(0.05)
view.draw()
size = view.framebuffer_size()
layer, shown = view.error_layer, view.session.shown(view.state)
layout = panels(size, False, view.state.mode, (0, 0, *size))
layer.draw(view.drawers.renderer, shown, "reference", layout, view.screen, size)
screen = view.read_screen(size)
target = RenderTarget(view.ctx, size, "rgba8")
layer.draw(view.drawers.renderer, shown, "reference", layout, target.fbo, size)
np.save(out / "screen.npy", screen)
np.save(out / "target.npy", target.read_rgb8())
(out / "text.txt").write_text(" | ".join(layer.last_text))
target.release()
view.close()
"""


@pytest.mark.window
def test_the_reference_map_drawn_offscreen_right_after_the_screen_is_the_screens(xdisplay, tmp_path) -> None:
    """The layer drawn into an offscreen target straight after the window's screen (as the kept picture is): the
    same picture, map and legend. With gl_FragCoord in panel_image.frag, Mesa 22.3's llvmpipe drew it upside down
    without its legend: nothing but the copies draws there against the reference."""
    import os
    import sys

    scene = write(tmp_path / "scene.toml", scene_text(size=(240, 180), mode="gouraud", subdivisions=1, p=30.0))
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    done = subprocess.run([sys.executable, "-c", _AFTER_SCREEN_SCRIPT, str(scene), str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "gouraud vs reference: RMSE" in (tmp_path / "text.txt").read_text()
    screen, target = (np.load(tmp_path / f"{name}.npy").astype(int) for name in ("screen", "target"))
    _legend_has_bar_and_text(target)
    assert (screen[:-LEGEND_HEIGHT].max(axis=2) > 40).sum() > 1000, "no map on the screen (all background)"
    assert np.abs(screen - target).max() <= TOLERANCE


@pytest.mark.window
def test_a_hover_in_the_error_view_keeps_its_picture(xdisplay, tmp_path) -> None:
    """Frames that only ImGui changes (the mouse over the panel's title) draw the error view at most once (into the
    kept picture) and show the same map right of the panel (its top third, above the HUD); a camera move draws
    it."""
    import os

    from support.hover import hover_counts

    scene = write(tmp_path / "scene.toml", scene_text(size=(400, 300), mode="gouraud", subdivisions=1))
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": xdisplay}
    counts = hover_counts(scene, tmp_path, env, error="truth", hover_y=8.0)
    assert counts["hover"] <= 1, f"six hover frames drew the error view {counts['hover']} times"
    assert counts["changed right of the panel"] == 0, counts
    assert counts["orbit"] == 1, counts


def test_e_cycles_off_truth_phong_reference_off() -> None:
    from shading_lab.window.keys import action_for_key
    from shading_lab.window.state import ViewState, transitions

    step = transitions()[action_for_key()["E"]]
    seen, state = [], ViewState()
    for _ in range(5):
        seen.append(state.error)
        state = step(state)
    assert seen == [None, "truth", "phong", "reference", None]


def test_a_mesh_without_exact_surface_says_so_in_its_panel(egl_renderer, tmp_path) -> None:
    """The layer drawn into an offscreen framebuffer of the headless context: against the truth a teapot panel
    has no map but the message naming the object, written into the panel above its legend."""
    from shading_lab.scene import load_scene
    from shading_lab.window.error_layer import ErrorLayer

    text = scene_text(size=SIZE).replace('primitive = "icosphere"\nsubdivisions = 2',
                                          'primitive = "teapot"\nsubdivisions = 2')
    scene = load_scene(write(tmp_path / "teapot.toml", text))
    egl_renderer.make_current()
    ctx = egl_renderer.ctx
    screen = ctx.simple_framebuffer(SIZE)
    layer = ErrorLayer(egl_renderer.resources)
    try:
        layer.draw(egl_renderer, scene, "truth", [("phong", (0, 0, *SIZE))], screen, SIZE)
        shot = np.frombuffer(screen.read(components=3), np.uint8).reshape(SIZE[1], SIZE[0], 3)[::-1]
    finally:
        layer.release()
        screen.release()
    assert "objects[0] is a 'teapot'" in layer.last_text[0] and "phong vs truth" in layer.last_text[0]
    message = _map_part(shot)
    assert (np.abs(message.astype(int) - SHEET).max(axis=2) <= TOLERANCE).mean() > 0.5, "no message sheet"
    assert (message.min(axis=2) > 200)[:SIZE[1] // 3].sum() > 100, "no message text"


def test_the_reference_map_beyond_memory_is_refused_in_its_panel(egl_renderer, tmp_path, monkeypatch) -> None:
    """The window's error view against the float64 reference checks its memory before it starts the job (the
    reference rasterizer needs about 520 bytes a pixel): beyond the limit the panel says so, and no job runs."""
    from shading_lab.scene import load_scene
    from shading_lab.window.error_layer import ErrorLayer

    monkeypatch.setenv("SHADING_LAB_MEMORY_LIMIT", "1K")
    scene = load_scene(write(tmp_path / "scene.toml", SCENE))
    egl_renderer.make_current()
    screen = egl_renderer.ctx.simple_framebuffer(SIZE)
    layer = ErrorLayer(egl_renderer.resources)
    try:
        layer.draw(egl_renderer, scene, "reference", [("gouraud", (0, 0, *SIZE))], screen, SIZE)
        assert layer._running is None
    finally:
        layer.release()
        screen.release()
    line = layer.last_text[0]
    assert "gouraud vs reference: the error view against the reference at 200x150 would need about" in line, line
    assert "($SHADING_LAB_MEMORY_LIMIT=1K)" in line and "the largest size of this shape that fits" in line, line
