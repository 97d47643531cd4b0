"""Every notebook in notebooks/ runs top to bottom in a real kernel (nbclient), and what it shows is checked.

The kernel is this interpreter (`sys.executable -m ipykernel_launcher`) with this checkout first on its PYTHONPATH,
from a kernel spec written to a temporary JUPYTER_PATH: nothing is registered globally. Checks per notebook:
no cell fails and none writes to stderr; every cell tagged `image` shows a PNG and no other cell does (so the
tags stay true); every PNG is non-blank; the first picture is the scene named in its cell's
`metadata.shading_lab.same_as_render`, equal (≤ 2/255) to what `shading-lab render` writes for it here.
"""

from __future__ import annotations

import base64
import io
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.cli import main

# one xdist worker runs the whole module (./lab test: --dist loadgroup), so its shared fixtures are built once
pytestmark = pytest.mark.xdist_group("notebooks")

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
KERNEL = "shading-lab-tests"
CELL_TIMEOUT_S = 300
TOLERANCE_8BIT = 2
IMAGE_TAG = "image"
WHICH_CODE = "import sys, shading_lab; print(sys.executable); print(shading_lab.__file__)"
"""A cell the test appends: which interpreter the kernel is and which shading_lab it imported."""


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory):
    """A kernel spec for this interpreter and checkout in a temporary JUPYTER_PATH, for this module only."""
    home = tmp_path_factory.mktemp("jupyter")
    spec = home / "kernels" / KERNEL
    spec.mkdir(parents=True)
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    spec.joinpath("kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "shading-lab tests", "language": "python", "env": {"PYTHONPATH": path}}))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("JUPYTER_PATH", str(home))
        mp.setenv("JUPYTER_RUNTIME_DIR", str(home / "runtime"))
        mp.setenv("IPYTHONDIR", str(home / "ipython"))
        yield


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def executed(request, kernel_env):
    """The notebook after running every cell (a failing cell fails the test with its traceback)."""
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(request.param, as_version=4)
    notebook.cells.append(nbformat.v4.new_code_cell(WHICH_CODE))
    NotebookClient(notebook, timeout=CELL_TIMEOUT_S, kernel_name=KERNEL,
                   resources={"metadata": {"path": str(request.param.parent)}}).execute()
    return notebook


def _code_cells(notebook) -> list:
    return [c for c in notebook.cells if c.cell_type == "code"]


def _pngs(cell) -> list[np.ndarray]:
    return [np.asarray(Image.open(io.BytesIO(base64.b64decode(o["data"]["image/png"]))).convert("RGB"))
            for o in cell.outputs if "image/png" in o.get("data", {})]


def _where(cell) -> str:
    return f"cell {cell.get('id', '?')} ({cell.source.splitlines()[0] if cell.source else 'empty'!r})"


@pytest.mark.slow
def test_the_kernel_is_this_interpreter_with_this_checkout(executed):
    which = executed.cells[-1]
    assert which.source == WHICH_CODE
    executable, package = which.outputs[0]["text"].split()
    assert Path(executable) == Path(sys.executable)
    assert Path(package).resolve() == ROOT / "shading_lab" / "__init__.py", "the kernel imported another shading_lab"


def test_there_is_the_lecture_notebook():
    assert ROOT / "notebooks" / "lecture.ipynb" in NOTEBOOKS


@pytest.mark.slow
def test_every_cell_runs_without_errors_or_warnings(executed):
    for cell in _code_cells(executed):
        assert cell.execution_count is not None, f"{_where(cell)} did not run"
        for output in cell.outputs:
            assert output.output_type != "error", f"{_where(cell)}: {output.get('ename')}: {output.get('evalue')}"
            assert output.get("name") != "stderr", f"{_where(cell)} wrote to stderr: {output.get('text')}"


@pytest.mark.slow
def test_the_cells_tagged_image_show_a_png_and_only_they(executed):
    for cell in _code_cells(executed):
        tagged = IMAGE_TAG in cell.metadata.get("tags", [])
        assert bool(_pngs(cell)) == tagged, f"{_where(cell)}: tagged {IMAGE_TAG!r}: {tagged}, shows a PNG: {not tagged}"


@pytest.mark.slow
def test_every_png_shown_is_a_picture_not_a_blank(executed):
    for cell in _code_cells(executed):
        for pixels in _pngs(cell):
            assert min(pixels.shape[:2]) >= 32, f"{_where(cell)}: a {pixels.shape} image"
            colours = pixels.astype(np.int32) @ np.array([1 << 16, 1 << 8, 1], np.int32)
            _, counts = np.unique(colours, return_counts=True)
            assert len(counts) >= 16 and counts.max() < 0.98 * colours.size, f"{_where(cell)}: a nearly uniform image"
            assert int(pixels.max()) - int(pixels.min()) >= 64, f"{_where(cell)}: no contrast"


@pytest.mark.slow
def test_the_first_picture_is_a_headless_render_of_its_scene(executed, tmp_path):
    first = next(c for c in _code_cells(executed) if _pngs(c))
    check = first.metadata.get("shading_lab", {}).get("same_as_render")
    assert check, f"{_where(first)}: the first picture names no scene (metadata.shading_lab.same_as_render)"
    out = tmp_path / "expected.png"
    argv = ["render", str(ROOT / check["scene"]), "-o", str(out)]
    if "size" in check:
        argv += ["--size", "{}x{}".format(*check["size"])]
    if "mode" in check:
        argv += ["--mode", check["mode"]]
    assert main(argv) == 0
    expected = np.asarray(Image.open(out).convert("RGB")).astype(int)
    shown = _pngs(first)[0].astype(int)
    assert shown.shape == expected.shape
    assert np.abs(shown - expected).max() <= TOLERANCE_8BIT, "the notebook's render differs from the command line's"
