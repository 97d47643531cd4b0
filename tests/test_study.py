"""The error-against-run-time sweep and the bench: what the numbers say and what the files carry (never speed)."""

from __future__ import annotations

import csv
import io
import json
import math
import re

import numpy as np
import pytest

from shading_lab.cli import main
from shading_lab.study import error_vs_time as ev
from shading_lab.metrics import error_figures
from shading_lab.progress import Progress
from shading_lab.study.scenes import at_level, builtin_scene

# one xdist worker runs the whole module (./lab test: --dist loadgroup), so its shared fixtures are built once
pytestmark = pytest.mark.xdist_group("study")

LEVELS = (0, 1, 2, 3, 4)

ISSUE_COLUMNS = (
    "render_ms_median", "render_ms_min", "render_ms_max", "read_ms_median", "read_ms_min", "read_ms_max",
    "rmse_8bit", "max_8bit", "p99_8bit", "rmse_rel", "max_rel", "p99_rel", "silhouette_mismatch",
    "reference_ms", "reference_max_diff_8bit", "reference_rmse_8bit", "triangles", "mode", "specular", "tessellation",
)
"""What the study records for every point: GPU times (render and read-back, median/min/max), errors against the truth
(RMSE, max, p99 in 8-bit and relative; silhouette separately), the reference's time and difference."""


def _config(**changes):
    scenes = tuple((n, builtin_scene(n)) for n in ("sphere", "torus"))
    base = dict(levels=LEVELS, size=(128, 96), frames=20, warmup=1, reference_max_triangles=None, name="test")
    return ev.full_config(scenes, **{**base, **changes})


@pytest.fixture(scope="module")
def sweep(egl_renderer) -> ev.SweepResult:
    return ev.run_sweep(_config(), renderer=egl_renderer)


def _series(rows, scene, mode, specular):
    return [r for r in sorted(rows, key=lambda r: r["level"])
            if r["scene"] == scene and r["mode"] == mode and r["specular"] == specular]


@pytest.mark.parametrize("scene", ["sphere", "torus"])
@pytest.mark.parametrize("specular", ev.SPECULARS)
@pytest.mark.parametrize("mode", ev.MODES)
def test_error_decreases_as_tessellation_grows(sweep, scene, mode, specular):
    series = _series(sweep.rows, scene, mode, specular)
    assert [r["level"] for r in series] == list(LEVELS)
    rmse = [r["rmse_8bit"] for r in series]
    assert all(b < a for a, b in zip(rmse, rmse[1:])), f"{scene} {mode}/{specular}: RMSE by level {rmse}"
    silhouette = [r["silhouette_mismatch"] for r in series]
    assert silhouette[-1] < silhouette[0]


ORDERED = [("sphere", level) for level in LEVELS] + [("torus", level) for level in LEVELS[1:]]
"""Where Phong < Gouraud < flat holds: every sphere level, and the torus from 16×8 segments on. The 8×4 torus
has a square tube (not a torus to any eye): there all three err by 45–55 8-bit units and Gouraud's blur edges
out Phong's misplaced highlight (docs/error-vs-time.md shows the numbers)."""


@pytest.mark.parametrize("scene, level", ORDERED)
@pytest.mark.parametrize("specular", ev.SPECULARS)
def test_phong_beats_gouraud_beats_flat_at_equal_tessellation(sweep, scene, specular, level):
    by_mode = {r["mode"]: r for r in sweep.rows
               if r["scene"] == scene and r["specular"] == specular and r["level"] == level}
    assert {r["triangles"] for r in by_mode.values()} == {by_mode["flat"]["triangles"]}
    assert by_mode["phong"]["rmse_8bit"] < by_mode["gouraud"]["rmse_8bit"] < by_mode["flat"]["rmse_8bit"], \
        {m: r["rmse_8bit"] for m, r in by_mode.items()}


def test_the_scenes_have_a_specular_highlight():
    from shading_lab.truth import truth_image

    for name in ("sphere", "torus"):
        scene = builtin_scene(name)
        with_ks = truth_image(scene, size=(128, 96)).radiance
        matte = truth_image(scene.with_render(terms=("ambient", "diffuse")), size=(128, 96)).radiance
        assert (with_ks - matte).max() > 0.3, f"{name} has no visible highlight"


def test_gpu_agrees_with_the_reference_on_every_point(sweep):
    """float32 against float64 is far below the tessellation error. Flat mode may colour a pixel on a shared edge
    from the neighbouring triangle (docs/compare.md), so only its RMSE is bounded, not its max."""
    for row in sweep.rows:
        assert row["reference_rmse_8bit"] <= 0.05, row
        if row["mode"] != "flat":
            assert row["reference_max_diff_8bit"] <= 2.0, row
        assert row["reference_coverage_mismatch"] <= 0.001 * row["width"] * row["height"] + 2, row


def test_csv_and_json_carry_every_column(sweep, tmp_path):
    written = ev.write_outputs(sweep, tmp_path, plot=False)
    assert {p.name for p in written} == {"results.csv", "results.json", "table.md"}
    with open(tmp_path / "results.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == ev.COLUMNS
        rows = list(reader)
    assert len(rows) == len(sweep.rows) == 2 * len(LEVELS) * 3 * 2
    for column in ISSUE_COLUMNS:
        assert column in ev.COLUMNS
        assert all(r[column] not in ("", None) for r in rows), column
    data = json.loads((tmp_path / "results.json").read_text())
    for key in ("machine", "renderer", "versions", "baseline_empty_frame", "reference", "timing", "errors"):
        assert key in data, key
    assert re.fullmatch(r".+ / .+ \((egl|osmesa)\)", data["renderer"]), data["renderer"]
    assert {"python", "numpy", "moderngl", "shading-lab"} <= set(data["versions"])
    assert data["machine"]["cpus"] >= 1
    assert all(set(ev.COLUMNS) <= set(r) for r in data["rows"])
    table = (tmp_path / "table.md").read_text()
    assert table.count("\n| sphere |") + table.count("\n| torus |") == len(sweep.rows)
    assert "## Findings" in table


def test_reference_skipped_above_the_limit_says_n_a(egl_renderer, tmp_path):
    config = _config(levels=(0, 3), speculars=("phong",), reference_max_triangles=1000)
    result = ev.run_sweep(config, renderer=egl_renderer)
    big = [r for r in result.rows if r["triangles"] > 1000]
    small = [r for r in result.rows if r["triangles"] <= 1000]
    assert big and small
    assert all(r["reference_ms"] is None for r in big)
    assert all(r["reference_ms"] is not None for r in small)
    ev.write_outputs(result, tmp_path, plot=False)
    text = (tmp_path / "results.csv").read_text()
    assert text.count("n/a") == len(big) * len(ev.REFERENCE_COLUMNS)
    data = json.loads((tmp_path / "results.json").read_text())
    assert "skipped" in data["reference"] and data["reference_skipped_points"] == len(big)


_SECOND_RUN = """
import json, sys
from shading_lab.study import error_vs_time as ev
from shading_lab.study.scenes import builtin_scene
scenes = tuple((n, builtin_scene(n)) for n in ("sphere", "torus"))
config = ev.full_config(scenes, levels=(0, 2, 4), size=(96, 72), frames=20, warmup=1, reference_max_triangles=None)
rows = ev.run_sweep(config).rows
json.dump([{c: r[c] for c in ev.ERROR_COLUMNS} for r in rows], sys.stdout)
"""


@pytest.mark.slow
def test_two_runs_agree_exactly_on_every_error_figure(egl_renderer):
    """One run here, one in a fresh process (its own context): every error figure identical, to the last bit."""
    import subprocess
    import sys

    config = _config(levels=(0, 2, 4), size=(96, 72))
    first = [{c: r[c] for c in ev.ERROR_COLUMNS} for r in ev.run_sweep(config, renderer=egl_renderer).rows]
    done = subprocess.run([sys.executable, "-c", _SECOND_RUN], capture_output=True, text=True, check=True)
    second = json.loads(done.stdout)
    assert len(first) == len(second) == 2 * 3 * 3 * 2
    assert first == second


def _cli(*argv: str):
    """Run the command in a fresh process, as a user would (and so that its context is its own)."""
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *argv], capture_output=True, text=True)


@pytest.mark.slow
def test_quick_runs_from_the_command_line(tmp_path):
    out = tmp_path / "quick"
    done = _cli("study", "error-vs-time", "--quick", "--out", str(out))
    assert done.returncode == 0, done.stderr
    for name in ("results.csv", "results.json", "table.md", "error_vs_time.png"):
        assert (out / name).is_file(), name
    assert (out / "error_vs_time.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "renderer:" in done.stdout and "baseline (empty frame" in done.stdout
    assert "error-vs-time [" in done.stderr and "100%" in done.stderr
    data = json.loads((out / "results.json").read_text())
    assert data["sweep"] == "quick" and all(r["reference_ms"] is not None for r in data["rows"])
    assert {r["scene"] for r in data["rows"]} == {"sphere", "torus", "plane"}


def test_stability_is_imported_only_when_chosen():
    import subprocess
    import sys

    code = ("import sys; from shading_lab.cli import main; rc = main(['study', 'error-vs-time', '--frames', '5']); "
            "print(rc, 'shading_lab.study.stability' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["2", "False"]
    assert "at least 20 timed frames" in done.stderr


def test_stability_reports_clearly_when_its_module_is_missing(monkeypatch, capsys):
    from shading_lab.commands import study

    real = study.importlib.import_module

    def missing(name: str, *args):
        if name == study.STABILITY_MODULE:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real(name, *args)

    monkeypatch.setattr(study.importlib, "import_module", missing)
    assert main(["study", "stability", "--out", "x"]) == 2
    err = capsys.readouterr().err
    assert "stability" in err and "not part of this installation" in err


def test_error_figures_by_hand():
    truth = np.zeros((2, 2, 3))
    truth[..., :] = 0.5
    image = truth.copy()
    image[0, 0] = [0.5 + 2 / 255, 0.5, 0.5]
    covered = np.ones((2, 2), bool)
    truth_covered = covered.copy()
    truth_covered[1, 1] = False
    f = error_figures(image, covered, truth, truth_covered)
    assert f.compared_pixels == 3 and f.silhouette_mismatch == 1
    assert f.max_8bit == pytest.approx(2.0)
    assert f.rmse_8bit == pytest.approx(math.sqrt(4 / 9))
    assert f.max_rel == pytest.approx((2 / 255) / 0.5)


def test_pareto_front():
    rows = [{"scene": "s", "specular": "phong", "render_ms_median": t, "rmse_8bit": e} for t, e in
            ((1.0, 10.0), (2.0, 5.0), (2.5, 6.0), (3.0, 1.0), (0.5, 20.0), (3.0, 2.0))]
    ev.mark_pareto(rows)
    assert [r["pareto"] for r in rows] == [True, True, False, True, True, False]


def test_progress_bar_counts_to_the_end():
    stream = io.StringIO()
    bar = Progress(20, "sweep", stream)
    for i in range(20):
        bar.step(f"point {i}")
    lines = stream.getvalue().splitlines()
    assert lines[-1].startswith("sweep [" + "#" * 28 + "] 20/20 100%")
    assert 10 <= len(lines) <= 12


def test_levels_set_every_tessellated_object():
    scene = at_level(builtin_scene("torus"), 3)
    params = dict(scene.objects[0].params)
    assert (params["major_segments"], params["minor_segments"]) == (64, 32)
    assert dict(at_level(builtin_scene("sphere"), 7).objects[0].params)["subdivisions"] == 7


def test_bench_baseline_draws_the_same_image(egl_renderer):
    from shading_lab.study.bench import bench_modes, bench_scene

    _, scene = bench_scene("teapot")
    results, renderer_string, triangles, _ = bench_modes(scene, (96, 72), frames=2, warmup=1, renderer=egl_renderer)
    assert [r.mode for r in results] == ["ambient", "flat", "gouraud", "phong"]
    assert triangles == 4032 and renderer_string
    for r in results:
        assert r.image_max_diff_8bit < 1.0, r.mode
        assert r.rgba8_max_levels <= 1, r.mode
        assert set(r.total) == {"lab", "lab-f32", "bare", "bare-f32"}


def test_bench_command_prints_every_mode():
    from shading_lab.paths import DEFAULT_SCENE

    done = _cli("bench", str(DEFAULT_SCENE), "--frames", "2", "--size", "64x48", "--cold", "1")
    assert done.returncode == 0, done.stderr
    for word in ("ambient", "flat", "gouraud", "phong", "bare-f32", "lab/bare", "renderer:", "cold start",
                 "bare moderngl script", "python -c pass", "render / bare = "):
        assert word in done.stdout, word


def test_the_bare_cold_script_draws_the_picture_render_draws(tmp_path):
    """The cold start's floor is a baseline of the same image: the bare script's PNG, made without the lab, lies
    within one 8-bit level of `render`'s, and the script imports nothing of shading_lab."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from PIL import Image

    from shading_lab.paths import DEFAULT_SCENE
    from shading_lab.scene import load_scene
    from shading_lab.study import bench

    spec = json.dumps(bench.bare_cold_spec(load_scene(DEFAULT_SCENE), (96, 72)))
    script = Path(bench.__file__).with_name("bare_cold.py")
    probe = f"import runpy, sys; sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__'); " \
            "print(sorted(m for m in sys.modules if m.startswith('shading_lab')))"
    done = subprocess.run([sys.executable, "-P", "-c", probe, str(script), spec, str(tmp_path / "bare.png")],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stdout + done.stderr
    assert _cli("render", str(DEFAULT_SCENE), "--size", "96x72", "-o", str(tmp_path / "lab.png")).returncode == 0
    bare, lab = (np.asarray(Image.open(tmp_path / name), int) for name in ("bare.png", "lab.png"))
    assert bare.shape == lab.shape == (72, 96, 3)
    assert np.abs(bare - lab).max() <= 1 and (lab != lab[0, 0]).any()


TIME_CLAIM = re.compile(r"\b(under|about|within|in|takes?)\s+(a|an|one|\d+(\.\d+)?)\s*"
                        r"(s|secs?|seconds?|mins?|minutes?|h|hours?)\b", re.IGNORECASE)
"""A running time stated in words: "under a minute", "about 3 min", "in 21 s"."""


@pytest.mark.parametrize("study", ["error-vs-time", "stability"])
def test_study_help_states_no_running_time(study, capsys):
    """A running time depends on the machine and its load; the help does not promise one (docs/error-vs-time.md
    quotes measured figures with the machine they were measured on)."""
    with pytest.raises(SystemExit) as done:
        main(["study", study, "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--out" in text
    assert not TIME_CLAIM.search(text), TIME_CLAIM.search(text)


def test_the_plot_of_one_scene_keeps_its_legend_and_footer_inside_the_figure(tmp_path):
    """One scene alone made a figure 4.2 inches wide, and the legend's row and the footer's long line ran off
    both sides: the figure's edge columns must hold no ink."""
    import numpy as np
    from PIL import Image

    from shading_lab.study.plot import plot_error_vs_time

    rows = [{"scene": "sphere", "specular": s, "mode": m, "level": lvl, "render_ms_median": 0.4 + lvl + i,
             "rmse_8bit": 40.0 / (1 + lvl) / (1 + i), "pareto": lvl == 4, "width": 160, "height": 120}
            for s in ("phong", "blinn") for i, m in enumerate(("flat", "gouraud", "phong")) for lvl in range(5)]
    meta = {"renderer": "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6 (egl)",
            "machine": {"cpu": "Intel(R) Xeon(R) Processor @ 2.00GHz", "cpus": 2}, "frames": 20}
    out = plot_error_vs_time(rows, meta, tmp_path / "plot.png")
    image = np.asarray(Image.open(out).convert("L"))
    edges = np.concatenate([image[:, :3], image[:, -3:]], axis=1)
    assert edges.min() > 200, "ink at the figure's left or right edge: the legend or the footer is cut off"
    assert (image[-45:] < 150).sum() > 200, "no footer"
