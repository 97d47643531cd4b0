"""`profile` and `lobe`: the plotted numbers are the renderer's and the lighting
function's, and the shipped Mach-band scene makes Gouraud's kinks plain."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import main
from shading_lab.errors import LabError
from shading_lab.features import Features
from shading_lab.figures.lobe import lobes
from shading_lab.draw_list import EyeLight
from shading_lab.reference.lighting import shade
from shading_lab.scene import Material, load_scene

ROOT = Path(__file__).resolve().parent.parent
MACH = ROOT / "scenes" / "mach_bands.toml"


def _paragraph(err: str) -> str:
    """The error paragraph on one line (cli.format_error wraps it, also after hyphens)."""
    return " ".join(err.replace("-\n", "-").split())


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=np.float64)


# --------------------------------------------------------------------------------------------
# profile

@pytest.mark.parametrize("scene, line, modes", [
    ("mach_bands.toml", ("--row", 37), ["gouraud", "phong"]),
    ("default.toml", ("--column", 51), ["flat", "gouraud", "phong"]),
], ids=["row-grey", "column-coloured"])
def test_profile_values_are_exactly_those_render_writes_to_npy(tmp_path: Path, capsys, scene, line, modes):
    out = tmp_path / "profile.png"
    assert main(["profile", f"scenes/{scene}", line[0], str(line[1]), "--mode", ",".join(modes),
                 "--size", "96x72", "-o", str(out)]) == 0
    assert Image.open(out).format == "PNG" and Image.open(out).size[0] > 300
    header, values = _read_csv(out.with_suffix(".csv"))
    position = "x" if line[0] == "--row" else "y"
    assert header == [position] + [f"{m}_{c}" for m in modes for c in "rgb"]
    for i, mode in enumerate(modes):
        npy = tmp_path / f"{mode}.npy"
        assert main(["render", f"scenes/{scene}", "--mode", mode, "--size", "96x72", "-o", str(npy)]) == 0
        image = np.load(npy)
        expected = image[line[1], :, :] if line[0] == "--row" else image[:, line[1], :]
        got = values[:, 1 + 3 * i:4 + 3 * i].astype(np.float32)
        assert np.array_equal(got, expected), mode
    assert np.array_equal(values[:, 0], np.arange(values.shape[0]))
    assert values.shape[0] == (96 if line[0] == "--row" else 72)


def test_profile_to_csv_alone_needs_no_plot(tmp_path: Path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    out = tmp_path / "line.csv"
    assert main(["profile", "scenes/mach_bands.toml", "--row", "10", "--size", "32x24", "-o", str(out)]) == 0
    header, values = _read_csv(out)
    assert header[0] == "x" and values.shape == (32, 1 + 3 * 3)
    assert not (tmp_path / "line.png").exists()


def test_profile_plot_without_matplotlib_names_the_extra(tmp_path: Path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert main(["profile", "scenes/mach_bands.toml", "--row", "10", "-o", str(tmp_path / "p.png")]) == 2
    err = _paragraph(capsys.readouterr().err)
    assert "pip install 'shading-lab[study]'" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == [], "nothing is drawn before the missing extra is reported"


@pytest.mark.parametrize("args, message", [
    (["--row", "72"], "--row 72 lies outside the 72-pixel-high image; a row from 0 to 71 was expected"),
    (["--column", "-1"], "--column -1 lies outside the 96-pixel-wide image"),
])
def test_a_line_outside_the_image_is_refused(tmp_path: Path, capsys, args, message):
    assert main(["profile", "scenes/mach_bands.toml", *args, "--size", "96x72", "-o", str(tmp_path / "p.csv")]) == 2
    assert message in _paragraph(capsys.readouterr().err)


def _largest_kink(image: np.ndarray, half: int = 24, margin: int = 6) -> float:
    """The largest bump of a row's profile above or below its chord over ±half pixels, in 8-bit levels, inside
    the object: for a piecewise linear profile, half/2 times the jump in slope at an edge."""
    best = 0.0
    for row in range(0, image.shape[0], 8):
        v = image[row, :, 0].astype(np.float64) * 255.0
        inside = np.nonzero(v > 0)[0]
        if len(inside) < 2 * (half + margin) + 1:
            continue
        i = np.arange(inside[0] + margin + half, inside[-1] - margin - half + 1)
        best = max(best, float(np.abs(v[i] - (v[i - half] + v[i + half]) / 2).max()))
    return best


def test_mach_bands_scene_makes_gouraud_kinks_plain_at_its_size(egl_renderer):
    """Gouraud's profile bends by at least 12 8-bit levels over ±24 pixels at some edge (the 80-triangle sphere
    of before: 6), and the comment explains Phong's terminator."""
    scene = load_scene(MACH)
    gouraud = egl_renderer.render(scene, mode="gouraud")
    assert gouraud.shape[:2] == (scene.render.size[1], scene.render.size[0])
    assert _largest_kink(gouraud) >= 12.0
    comment = " ".join(line.lstrip("# ") for line in MACH.read_text().splitlines() if line.startswith("#"))
    assert "terminator" in comment and "max(0, n·l)" in comment and "not a band" in " ".join(comment.split())


# --------------------------------------------------------------------------------------------
# lobe

def _shade_towards(angle: float, incidence: float, material: Material, features: Features) -> float:
    """The reference's shade for a unit directional light, built here from the angles."""
    t, a = math.radians(incidence), math.radians(angle)
    light = EyeLight("directional", np.ones(3), np.zeros(3), np.array([-math.sin(t), math.cos(t), 0.0]),
                     np.array([math.sin(t), -math.cos(t), 0.0]), np.array([1.0, 0.0, 0.0]), -1.0, 0.0)
    view = np.array([math.sin(a), math.cos(a), 0.0])
    return float(shade(np.zeros(3), np.array([0.0, 1.0, 0.0]), view, material, np.zeros(3), (light,), features)[0])


@pytest.mark.parametrize("incidence", [0.0, 30.0, 62.5])
def test_lobe_radii_at_the_mirror_direction_and_at_90_degrees_are_the_lighting_functions(incidence):
    kd, ks = 0.6, 0.4
    data = lobes([1, 10, 100], incidence=incidence, kd=kd, ks=ks)
    mirror = int(np.flatnonzero(data.angles == incidence)[0])
    grazing = int(np.flatnonzero(data.angles == 90.0)[0])
    t = math.radians(incidence)
    assert data.diffuse == pytest.approx(np.full(data.angles.shape, kd * math.cos(t)), rel=1e-12)
    diffuse_only = Features(num_dir=1, ambient=False, specular=False)
    assert data.diffuse[grazing] == _shade_towards(90.0, incidence, Material(kd=(kd,) * 3), diffuse_only)
    for model in ("phong", "blinn"):
        for p in (1.0, 10.0, 100.0):
            curve = data.specular[(model, p)]
            features = Features(num_dir=1, ambient=False, diffuse=False, blinn=model == "blinn")
            material = Material(kd=(0, 0, 0), ks=(ks,) * 3, shininess=p)
            assert curve[mirror] == _shade_towards(incidence, incidence, material, features)
            assert curve[grazing] == _shade_towards(90.0, incidence, material, features)
            # independently: e = r gives e·r = 1 and h = n; at 90°, e·r = sin t and n·h = cos t / |l + e|
            assert curve[mirror] == pytest.approx(ks, rel=1e-12)
            s = math.sin(t) if model == "phong" else math.cos(t) / math.sqrt(2.0 - 2.0 * math.sin(t))
            assert curve[grazing] == pytest.approx(ks * s ** p, rel=1e-9, abs=1e-16)
            assert np.argmax(curve) == mirror or curve.max() == curve[mirror]


def test_lobe_writes_the_png_and_refuses_bad_input(tmp_path: Path, capsys):
    out = tmp_path / "lobe.png"
    assert main(["lobe", "--p", "1,10,100", "--incidence", "30", "--specular", "both", "-o", str(out)]) == 0
    image = Image.open(out)
    assert image.format == "PNG" and image.size[0] > 1.6 * image.size[1], "Phong and Blinn-Phong side by side"
    single = tmp_path / "phong.png"
    assert main(["lobe", "--specular", "phong", "--kd", "0", "-o", str(single)]) == 0
    assert Image.open(single).size[0] < image.size[0]
    assert main(["lobe", "--incidence", "90", "-o", str(tmp_path / "x.png")]) == 2
    assert "below 90 degrees" in _paragraph(capsys.readouterr().err)
    assert main(["lobe", "--ks", "1.5", "-o", str(tmp_path / "x.png")]) == 2
    assert "--ks 1.5: a coefficient from 0 to 1" in _paragraph(capsys.readouterr().err)
    with pytest.raises(LabError, match="Phong exponents"):
        lobes([-1.0])
    assert not (tmp_path / "x.png").exists()


def test_gouraud_bends_at_the_marked_edges_and_only_there():
    """The marks come from the geometry; the rendered Gouraud profile is smooth between two neighbouring marks
    (perspective-correct interpolation curves it a little) and changes slope sharply at each one."""
    from shading_lab.figures.profile import render_profile

    profile = render_profile(load_scene(MACH), ["gouraud"], "row", 150, size=(384, 384))
    v = profile.values[0][:, 0].astype(np.float64)
    inside = np.flatnonzero(v > 0)
    edges = profile.edges
    assert len(edges) >= 4
    assert edges[0] == pytest.approx(inside[0], abs=1.0) and edges[-1] == pytest.approx(inside[-1], abs=1.0)
    bend = np.abs(np.diff(v, 2))
    for a, b in zip(edges[:-1], edges[1:]):
        x = np.arange(math.ceil(a) + 2, math.floor(b) - 1)
        assert len(x) > 10 and bend[x - 1].max() < 2e-4, (a, b)
    for mark in edges[1:-1]:
        i = int(round(mark))
        left, right = (v[i - 2] - v[i - 6]) / 4, (v[i + 6] - v[i + 2]) / 4
        assert abs(right - left) > 2e-3, mark


def test_figure_outputs_that_are_folders_or_special_files_are_refused_before_drawing(tmp_path: Path, capsys,
                                                                                       monkeypatch):
    import os

    from shading_lab.figures import lobe as lobe_module
    from shading_lab.gpu import renderer as renderer_module

    monkeypatch.setattr(lobe_module, "lobes", lambda *a, **k: pytest.fail("computed before checking"))
    monkeypatch.setattr(renderer_module.Renderer, "__init__", lambda *a, **k: pytest.fail("drew before checking"))
    (tmp_path / "folder.png").mkdir()
    assert main(["lobe", "-o", str(tmp_path / "folder.png")]) == 2
    assert "is a folder" in _paragraph(capsys.readouterr().err)
    os.mkfifo(tmp_path / "pipe.csv")
    assert main(["profile", "scenes/mach_bands.toml", "--row", "1", "-o", str(tmp_path / "pipe.png")]) == 2
    assert "not a regular file" in _paragraph(capsys.readouterr().err)
    assert not (tmp_path / "pipe.png").exists()


# --------------------------------------------------------------------------------------------
# labels of mode sheets

SHEET_W, SHEET_H = 120, 90
STRIP = 18
"""`image.labelled_row`'s caption strip for panels SHEET_H high: max(18, H // 14)."""


def _sheet(tmp_path: Path, name: str, *options: str, command: str = "render") -> np.ndarray:
    out = tmp_path / f"{name}.png"
    extra = ("--frames", "1") if command == "turntable" else ()
    assert main([command, "scenes/default.toml", *extra, "--mode", "flat,phong", "--size", f"{SHEET_W}x{SHEET_H}",
                 *options, "-o", str(out)]) == 0
    return np.asarray(Image.open(out).convert("RGB"))


def _expected_strip(text: str, width: int) -> np.ndarray:
    """The caption drawn here, independently: Pillow's default font centred on the sheet's dark strip."""
    from PIL import ImageDraw, ImageFont

    strip = Image.new("RGB", (width, STRIP), (24, 24, 24))
    draw = ImageDraw.Draw(strip)
    font = ImageFont.load_default(size=max(12, int(STRIP * 0.7)))
    draw.text(((width - draw.textlength(text, font=font)) / 2, STRIP * 0.12), text, fill=(235, 235, 235), font=font)
    return np.asarray(strip)


def test_a_sheet_of_the_lectures_model_says_only_the_modes(tmp_path: Path):
    sheet = _sheet(tmp_path, "plain")
    assert sheet.shape == (SHEET_H + STRIP, 2 * SHEET_W + 4, 3)


def test_a_sheet_names_the_specular_variant_and_the_terms_when_they_are_not_the_default(tmp_path: Path):
    width = 2 * SHEET_W + 4
    blinn = _sheet(tmp_path, "blinn", "--specular", "blinn")
    assert blinn.shape == (SHEET_H + 2 * STRIP, width, 3)
    np.testing.assert_array_equal(blinn[:STRIP], _expected_strip("Blinn-Phong (n·h) specular", width))
    for i, mode in enumerate(("flat", "phong")):
        alone = tmp_path / f"{mode}.png"
        assert main(["render", "scenes/default.toml", "--mode", mode, "--specular", "blinn", "--size",
                     f"{SHEET_W}x{SHEET_H}", "-o", str(alone)]) == 0
        x = i * (SHEET_W + 4)
        np.testing.assert_array_equal(blinn[STRIP:STRIP + SHEET_H, x:x + SHEET_W],
                                      np.asarray(Image.open(alone).convert("RGB")), err_msg=mode)
    from_scene = _sheet(tmp_path, "blinn-scene", "--set", "render.specular=blinn")
    np.testing.assert_array_equal(from_scene[:STRIP], blinn[:STRIP])

    terms = _sheet(tmp_path, "terms", "--set", 'render.terms=["ambient", "diffuse"]')
    np.testing.assert_array_equal(terms[:STRIP], _expected_strip("terms: ambient + diffuse", width))
    without_specular = _sheet(tmp_path, "terms-blinn", "--specular", "blinn", "--set",
                              'render.terms=["ambient", "diffuse"]')
    np.testing.assert_array_equal(without_specular[:STRIP], terms[:STRIP], err_msg="no variant without the term")
    both = _sheet(tmp_path, "both", "--specular", "blinn", "--set", 'render.terms=["diffuse", "specular"]')
    inked = np.abs(both[:STRIP].astype(int) - 24).sum(axis=-1) > 100
    assert inked[:, :SHEET_W // 2].any() and inked[:, -SHEET_W // 2:].any(), "the long note is shrunk to fit"
    assert not inked[:, :4].any() and not inked[:, -4:].any()


def test_turntable_frames_carry_the_same_labels(tmp_path: Path):
    frame = _sheet(tmp_path, "turn", "--specular", "blinn", command="turntable")
    np.testing.assert_array_equal(frame, _sheet(tmp_path, "still", "--specular", "blinn"))


def test_grid_title_names_the_terms_and_drops_p_without_the_specular_term():
    from shading_lab.figures.grid import build_grid, parse_vary, title

    base = load_scene(ROOT / "scenes" / "default.toml")
    diffuse = base.with_values({"render.terms": ["ambient", "diffuse"]})
    g = build_grid(diffuse, [parse_vary("objects[0].material.kd=[1,1,1],[1,0,0]")], [None])
    assert title(g, "d.toml", "blinn") == "d.toml · phong mode · no specular term · terms: ambient + diffuse"
    g = build_grid(base.with_values({"render.terms": ["specular"]}), [parse_vary("objects[0].material.shininess=1,2")],
                   ["phong"])
    assert title(g, "d.toml", None) == "d.toml · phong mode · phong specular · terms: specular"
    g = build_grid(base, [parse_vary('render.terms=["diffuse"],["specular"]')], [None])
    assert title(g, "d.toml", None) == "d.toml · phong mode · phong specular · p = 40"


# --------------------------------------------------------------------------------------------
# compare's diff.png legend

DW, DH = 40, 30


def _comparison(delta_by_column: bool = True, tolerance=None):
    """A synthetic comparison: reference red = k/255 in column k, GPU black, one object covering everything,
    except a GPU-only pixel at (0, 0) and a reference-only pixel at (DH - 1, 0)."""
    from shading_lab.compare import TOLERANCE, compare_images

    reference = np.zeros((DH, DW, 3))
    reference[:, :, 0] = np.arange(DW)[None, :] / 255.0
    gpu = np.zeros((DH, DW, 3), np.float32)
    owner = np.zeros((DH, DW), np.int32)
    coverage = np.ones((DH, DW), bool)
    owner[0, 0] = -1
    coverage[DH - 1, 0] = False
    return compare_images(gpu, coverage, reference, owner, tolerance=tolerance or TOLERANCE)


def test_diff_png_is_the_heatmap_with_a_legend_underneath(tmp_path: Path):
    from shading_lab.figures.diff_image import diff_heatmap, write_images

    c = _comparison()
    write_images(c, tmp_path)
    diff = np.asarray(Image.open(tmp_path / "diff.png").convert("RGB"))
    np.testing.assert_array_equal(diff[:DH, :DW], diff_heatmap(c), err_msg="the heatmap's own pixels changed")
    legend = diff[DH:]
    assert legend.shape[0] > 100 and legend.shape[1] >= 300, "a legend big enough to read"
    assert len(np.unique(legend.reshape(-1, 3), axis=0)) > 10


def test_legend_colour_bar_maps_the_8_bit_scale_monotonically_to_the_heatmaps_greys():
    from shading_lab.compare import Tolerance
    from shading_lab.figures.diff_image import LEGEND_LEVELS, diff_heatmap, diff_image, legend_entries

    c = _comparison(tolerance=Tolerance(max_abs_diff=255))
    heat, image = diff_heatmap(c), diff_image(c)
    row = DH // 2
    assert list(c.delta[row]) == list(range(DW)), "column k differs by k levels"
    cells = legend_entries(c.tolerance)[:len(LEGEND_LEVELS)]
    sampled = []
    for k, cell in zip(LEGEND_LEVELS, cells):
        x0, y0, x1, y1 = cell.box
        colour = image[DH + (y0 + y1) // 2, (x0 + x1) // 2]
        sampled.append(int(colour[0]))
        covered = range(k, 256) if k == LEGEND_LEVELS[-1] else [k]
        for level in (v for v in covered if v < DW):
            np.testing.assert_array_equal(heat[row, level], colour, err_msg=f"|Δ| = {level}")
    assert LEGEND_LEVELS[0] == 0 and cells[-1].text.endswith("+")
    assert sampled == sorted(sampled) and len(set(sampled)) == len(sampled) and sampled[-1] == 255


@pytest.mark.parametrize("words, pixel", [("GPU only", (0, 0)), ("reference only", (DH - 1, 0)),
                                          ("over tolerance", (DH // 2, DW - 1))])
def test_legend_swatches_are_the_colours_the_heatmap_gives_those_pixels(words: str, pixel: tuple[int, int]):
    from shading_lab.figures.diff_image import diff_heatmap, diff_image, legend_entries

    c = _comparison()
    image = diff_image(c)
    entry = next(e for e in legend_entries(c.tolerance) if words in e.text)
    x0, y0, x1, y1 = entry.box
    np.testing.assert_array_equal(image[DH + (y0 + y1) // 2, (x0 + x1) // 2], diff_heatmap(c)[pixel])
