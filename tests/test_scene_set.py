"""`--set PATH=VALUE`, `Scene.with_values`, `--mode` lists and the Python API (`render(path)`, `dir(shading_lab)`).

Every `--set` image is checked against `render` of a copy of the scene file edited as text by the test,
so the expectation does not come from the code under test.
"""

from __future__ import annotations

import subprocess
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab.errors import SceneError
from shading_lab.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent

SCENE = """\
[render]
size = [48, 36]
mode = "phong"

[camera]
position = [0.0, 0.5, 4.0]

[[lights]]
type = "directional"
direction = [-0.5, -0.6, -0.7]
color = [1.0, 1.0, 1.0]

[[lights]]
type = "point"
position = [2.0, 2.0, 2.0]
color = [0.5, 0.5, 0.5]

[[objects]]
primitive = "icosphere"
subdivisions = 2
[objects.material]
ks = [0.6, 0.6, 0.6]
shininess = 40.0
"""

EDITS = {
    "render.mode=gouraud": ('mode = "phong"', 'mode = "gouraud"'),
    "objects[0].material.shininess=10": ("shininess = 40.0", "shininess = 10"),
    "lights[1].position=[1, 2, 3]": ("position = [2.0, 2.0, 2.0]", "position = [1, 2, 3]"),
    "lights[0].color=[1, 0.2, 0.2]": ("color = [1.0, 1.0, 1.0]", "color = [1, 0.2, 0.2]"),
    "camera.fov_y=30": ("[camera]\n", "[camera]\nfov_y = 30\n"),
}


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shading_lab.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _pixels(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path))


@pytest.mark.slow
@pytest.mark.parametrize("argument", list(EDITS))
def test_set_draws_what_render_draws_of_the_edited_file(tmp_path: Path, argument: str):
    old, new = EDITS[argument]
    assert SCENE.count(old) == 1
    _write(tmp_path, "scene.toml", SCENE)
    _write(tmp_path, "edited.toml", SCENE.replace(old, new))
    setting = _cli("render", "scene.toml", "--set", argument, "-o", "set.png", cwd=tmp_path)
    assert setting.returncode == 0, setting.stderr
    assert _cli("render", "edited.toml", "-o", "edited.png", cwd=tmp_path).returncode == 0
    assert _cli("render", "scene.toml", "-o", "plain.png", cwd=tmp_path).returncode == 0
    assert np.array_equal(_pixels(tmp_path / "set.png"), _pixels(tmp_path / "edited.png"))
    assert not np.array_equal(_pixels(tmp_path / "set.png"), _pixels(tmp_path / "plain.png")), "the edit shows"


@pytest.mark.slow
def test_several_sets_apply_together_and_the_last_of_one_path_wins(tmp_path: Path):
    _write(tmp_path, "scene.toml", SCENE)
    edited = SCENE.replace('mode = "phong"', 'mode = "flat"').replace("shininess = 40.0", "shininess = 5")
    _write(tmp_path, "edited.toml", edited)
    result = _cli("render", "scene.toml", "--set", "render.mode=gouraud", "--set", "render.mode=flat",
                  "--set", "objects[0].material.shininess=5", "-o", "set.npy", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert _cli("render", "edited.toml", "-o", "edited.npy", cwd=tmp_path).returncode == 0
    assert np.array_equal(np.load(tmp_path / "set.npy"), np.load(tmp_path / "edited.npy"))


BAD_SETS = {
    "unknown key": ("objects[0].material.shinyness=10",
                    ["--set objects[0].material.shinyness=10", "key 'objects[0].material.shinyness' = 10",
                     "is not a key of [objects.material]", "did you mean 'shininess'?"]),
    "out of range": ("objects[0].material.shininess=-5",
                     ["scene.toml, --set objects[0].material.shininess=-5", "key 'objects[0].material.shininess' is -5",
                      "a number of 0 or more was expected"]),
    "wrong choice": ("render.mode=gourad", ["key 'render.mode' is \"gourad\"", "did you mean 'gouraud'?"]),
    "index out of range": ("lights[2].position=[1, 2, 3]",
                           ["--set lights[2].position=[1, 2, 3]", "index 2 of 'lights' is out of range",
                            "the scene has 2 [[lights]] tables, lights[0] to lights[1]"]),
    "index into a value": ("lights[0].color[5]=1", ["index 5 of 'lights[0].color' is out of range", "3 entries"]),
    "key of another light type": ("lights[0].position=[1, 2, 3]",
                                  ["key 'lights[0].position'", "not a key of a directional light",
                                   "only point and spot lights have it"]),
    "not TOML": ("lights[0].color=[1, 0.2", ["--set 'lights[0].color=[1, 0.2'", "'[1, 0.2' is not a TOML value"]),
    "no equals sign": ("render.mode", ["--set 'render.mode'", "PATH=VALUE was expected", "there is no '='"]),
    "not a key path": ("objects..name=x", ["'objects..name' is not a key path"]),
    "two values": ("render.mode='flat'\ncull = 'none'", ["holds more than one value"]),
}


@pytest.mark.parametrize("case", list(BAD_SETS))
def test_a_bad_set_is_one_paragraph_and_exit_2(tmp_path: Path, case: str):
    argument, expected = BAD_SETS[case]
    _write(tmp_path, "scene.toml", SCENE)
    result = _cli("render", "scene.toml", "--set", argument, "-o", "out.png", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    message = " ".join(result.stderr.split())
    assert message.startswith("shading-lab: error: ") and "Traceback" not in message
    for part in expected:
        assert part in message, f"{part!r} not in {message!r}"
    assert not (tmp_path / "out.png").exists()


def test_set_errors_are_the_loaders_messages(tmp_path: Path):
    """The same wrong value written in the file and given by --set: the same sentence after the location."""
    _write(tmp_path, "scene.toml", SCENE)
    _write(tmp_path, "bad.toml", SCENE.replace("shininess = 40.0", "shininess = -5"))
    from_file = " ".join(_cli("render", "bad.toml", "-o", "x.png", cwd=tmp_path).stderr.split())
    from_set = " ".join(_cli("render", "scene.toml", "--set", "objects[0].material.shininess=-5", "-o", "x.png",
                             cwd=tmp_path).stderr.split())
    assert from_file.split(": key ", 1)[1] == from_set.split(": key ", 1)[1]


@pytest.mark.parametrize("command", [["compare", "--out", "cmp"], ["bench", "--frames", "1", "--cold", "0"]])
def test_compare_and_bench_take_set(tmp_path: Path, command: list[str]):
    _write(tmp_path, "scene.toml", SCENE)
    name, *rest = command
    result = _cli(name, "scene.toml", "--set", "objects[0].material.shinyness=1", *rest, cwd=tmp_path)
    assert result.returncode == 2 and "did you mean 'shininess'?" in " ".join(result.stderr.split())


def test_view_loads_its_scene_with_the_sets(tmp_path: Path):
    """The window's loader (used at start and on every reload) applies --set like render does."""
    from shading_lab.cli import build_parser
    from shading_lab.commands.common import scene_loader

    path = _write(tmp_path, "scene.toml", SCENE)
    args = build_parser("view").parse_args(["view", str(path), "--set", "objects[0].material.shininess=3",
                                            "--mode", "gouraud,phong"])
    assert args.mode == "gouraud"
    assert scene_loader(args)(path).objects[0].material.shininess == 3.0
    with pytest.raises(SystemExit):
        build_parser("view").parse_args(["view", str(path), "--mode", "all"])


# --------------------------------------------------------------------------------------------
# --mode lists


@pytest.mark.slow
def test_mode_list_draws_those_panels_side_by_side(tmp_path: Path):
    _write(tmp_path, "scene.toml", SCENE)
    assert _cli("render", "scene.toml", "--mode", "gouraud,phong", "-o", "two.png", cwd=tmp_path).returncode == 0
    assert _cli("render", "scene.toml", "--mode", "gouraud,phong", "-o", "two.npy", cwd=tmp_path).returncode == 0
    singles = {}
    for mode in ("gouraud", "phong"):
        assert _cli("render", "scene.toml", "--mode", mode, "-o", f"{mode}.png", cwd=tmp_path).returncode == 0
        assert _cli("render", "scene.toml", "--mode", mode, "-o", f"{mode}.npy", cwd=tmp_path).returncode == 0
        singles[mode] = _pixels(tmp_path / f"{mode}.png")
    sheet = _pixels(tmp_path / "two.png")
    w, h, gap = 48, 36, 4
    assert sheet.shape[1] == 2 * w + gap and sheet.shape[0] > h
    assert np.array_equal(sheet[:h, :w], singles["gouraud"])
    assert np.array_equal(sheet[:h, w + gap:], singles["phong"])
    stacked = np.concatenate([np.load(tmp_path / "gouraud.npy"), np.load(tmp_path / "phong.npy")], axis=1)
    assert np.array_equal(np.load(tmp_path / "two.npy"), stacked)


def test_a_wrong_mode_in_a_list_is_named(tmp_path: Path):
    _write(tmp_path, "scene.toml", SCENE)
    result = _cli("render", "scene.toml", "--mode", "gouraud,phongg", "-o", "x.png", cwd=tmp_path)
    assert result.returncode == 2 and "'phongg' is not a shading mode (did you mean 'phong'?)" in result.stderr


def test_compare_runs_each_mode_of_a_list(tmp_path: Path):
    _write(tmp_path, "scene.toml", SCENE)
    result = _cli("compare", "scene.toml", "--mode", "flat,phong", "--out", "cmp", cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert sorted(p.name for p in (tmp_path / "cmp").iterdir()) == ["flat", "phong"]


# --------------------------------------------------------------------------------------------
# Scene.with_values and the Python API


def test_with_values_refuses_what_the_loader_refuses(tmp_path: Path):
    scene = load_scene(_write(tmp_path, "scene.toml", SCENE))
    with pytest.raises(SceneError) as caught:
        scene.with_values({"objects[0].material.shininess": -5})
    assert str(caught.value) == (f"{tmp_path / 'scene.toml'}, with_values: key 'objects[0].material.shininess' is -5, "
                                 "but a number of 0 or more was expected.")
    with pytest.raises(SceneError, match=r"did you mean 'shininess'\?"):
        scene.with_values({"objects[0].material.shinyness": 5})
    with pytest.raises(SceneError, match=r"index 1 of 'objects' is out of range; the scene has 1 \[\[objects\]\] "):
        scene.with_values({"objects[1].material.shininess": 5})
    with pytest.raises(SceneError, match="the scene has no \\[\\[lights\\]\\] tables"):
        replace(scene, lights=()).with_values({"lights[0].color": [1, 1, 1]})


def test_with_values_gives_the_scene_of_the_edited_file(tmp_path: Path):
    scene = load_scene(_write(tmp_path, "scene.toml", SCENE))
    edited = SCENE.replace("shininess = 40.0", "shininess = 10").replace("position = [2.0, 2.0, 2.0]",
                                                                        "position = [1, 2, 3]")
    expected = load_scene(_write(tmp_path, "edited.toml", edited))
    got = scene.with_values({"objects[0].material.shininess": 10, "lights[1].position": (1, 2, 3)})
    assert got.path == scene.path and replace(got, path=expected.path) == expected
    assert scene.with_values({}) == scene


def test_with_values_keeps_changes_made_with_replace_and_mesh_paths(tmp_path: Path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    text = SCENE.replace('primitive = "icosphere"\nsubdivisions = 2', 'mesh = "meshes/tri.obj"')
    scene = load_scene(_write(tmp_path, "scene.toml", text)).with_render(mode="flat")
    got = scene.with_values({"objects[0].translate": [0, 1, 0]})
    assert got.render.mode == "flat" and got.objects[0].translate == (0.0, 1.0, 0.0)
    assert got.objects[0].mesh == (tmp_path / "meshes" / "tri.obj").resolve()


def test_with_values_warns_only_about_the_values_it_changed(tmp_path: Path):
    from shading_lab.errors import SceneWarning

    with pytest.warns(SceneWarning):
        scene = load_scene(_write(tmp_path, "scene.toml", SCENE.replace("ks = [0.6, 0.6, 0.6]", "ks = [2, 0, 0]")))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)
        scene.with_values({"objects[0].material.shininess": 3})
    with pytest.warns(SceneWarning, match=r"with_values: key 'objects\[0\].material.kd': a coefficient above 1"):
        scene.with_values({"objects[0].material.kd": [1.5, 0, 0]})


def test_render_takes_a_path_and_a_mode_list(tmp_path: Path):
    import shading_lab

    path = _write(tmp_path, "scene.toml", SCENE)
    scene = load_scene(path)
    one = shading_lab.render(scene, mode="gouraud")
    assert np.array_equal(shading_lab.render(str(path), mode="gouraud"), one)
    assert np.array_equal(shading_lab.render(path, mode="gouraud"), one)
    four = shading_lab.render(path, mode="all")
    assert list(four) == ["ambient", "flat", "gouraud", "phong"] and np.array_equal(four["gouraud"], one)
    two = shading_lab.render(path, mode="phong,gouraud")
    assert list(two) == ["phong", "gouraud"] and np.array_equal(two["gouraud"], one)
    assert list(shading_lab.render(path, mode=["flat"])) == ["flat"]
    with pytest.raises(shading_lab.LabError, match="did you mean 'phong'"):
        shading_lab.render(path, mode="phongg")


def test_the_api_sheet_is_the_cli_sheet(tmp_path: Path):
    import shading_lab

    _write(tmp_path, "scene.toml", SCENE)
    assert _cli("render", "scene.toml", "--mode", "flat,phong", "-o", "two.png", cwd=tmp_path).returncode == 0
    images = shading_lab.render(tmp_path / "scene.toml", mode="flat,phong")
    sheet = shading_lab.labelled_row([shading_lab.to_8bit(im) for im in images.values()], ["Flat", "Phong"])
    assert np.array_equal(sheet, _pixels(tmp_path / "two.png"))


def test_dir_shows_the_public_names_and_each_one_resolves():
    import shading_lab

    public = {"render", "load_scene", "Scene", "Renderer", "to_8bit", "labelled_row", "LabError", "SceneError",
              "SceneWarning", "MODES"}
    names = set(dir(shading_lab))
    assert public <= names and not {"importlib", "Any", "TYPE_CHECKING"} & names
    for name in public:
        assert getattr(shading_lab, name) is not None
    assert all(getattr(shading_lab, name).__doc__ for name in ("render", "to_8bit", "labelled_row", "load_scene"))


def test_the_scene_package_imports_neither_numpy_nor_gl():
    """The light-block limits come from shader_abi.py, plain Python: loading a scene needs no NumPy or GL."""
    code = ("import sys, shading_lab.scene as s; s.load_scene('scenes/default.toml'); "
            "print(sorted(m for m in ('numpy', 'moderngl', 'glfw', 'shading_lab.gpu.blocks') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[]", result.stdout + result.stderr
