"""The versions the lab is installed with: the library internals it reads are there (imgui-bundle's, under a pin
of releases that have them), and constraints.txt, which ./lab and CI install with, fits pyproject's ranges."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

from support.scenes import ROOT

PIN_HINT = ("pyproject.toml's panel extra pins imgui-bundle to releases the lab was run on; a new release that "
            "renames this needs the code that reads it changed, then the pin moved")


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _constraints() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pins[re.sub(r"[-_.]+", "-", name).lower()] = version.strip()
    return pins


def test_imgui_internals_the_window_reads_are_there():
    """window/gui.py reads the context's input_events_queue (ImGui takes one queued event per frame) and
    window/imgui_gl.py a draw list's _owner_name (the foreground list is drawn each frame, the rest cached)."""
    from imgui_bundle import imgui

    from shading_lab.window.imgui_gl import FOREGROUND

    version = metadata.version("imgui-bundle")
    ctx = imgui.create_context()
    try:
        io = imgui.get_io()
        io.set_ini_filename(None)
        io.display_size = imgui.ImVec2(200, 100)
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        queue = getattr(ctx, "input_events_queue", None)
        assert queue is not None and hasattr(queue, "size"), (
            f"imgui-bundle {version}: the ImGui context has no input_events_queue with size(), which "
            f"window/gui.py reads; {PIN_HINT}")
        before = queue.size()
        io.add_mouse_pos_event(3.0, 4.0)
        assert ctx.input_events_queue.size() == before + 1, f"imgui-bundle {version}: input_events_queue does not count queued events"
        for _ in range(2):
            io.delta_time = 1 / 60
            imgui.new_frame()
            imgui.begin("pinned")
            imgui.text("a line")
            imgui.end()
            imgui.get_foreground_draw_list().add_line(imgui.ImVec2(0, 0), imgui.ImVec2(5, 5), 0xFFFFFFFF)
            imgui.render()
        lists = list(imgui.get_draw_data().cmd_lists)
        assert lists and all(hasattr(c, "_owner_name") for c in lists), (
            f"imgui-bundle {version}: draw lists have no _owner_name, which window/imgui_gl.py reads; {PIN_HINT}")
        names = [c._owner_name for c in lists]
        assert FOREGROUND in names and "pinned" in names, (
            f"imgui-bundle {version}: draw lists are named {names}, not {FOREGROUND!r} and the window's name; {PIN_HINT}")
    finally:
        imgui.destroy_context(ctx)


def _requirements() -> list[Requirement]:
    """What `pip install -e .[test]` installs: the dependencies, the test extra and the extras it names."""
    project = _pyproject()["project"]
    extras, found = project["optional-dependencies"], [Requirement(r) for r in project["dependencies"]]
    todo, seen = ["test"], set()
    while todo:
        extra = todo.pop()
        seen.add(extra)
        for r in map(Requirement, extras[extra]):
            if r.name == "shading-lab":
                todo += sorted(r.extras - seen)
            else:
                found.append(r)
    return found


@pytest.mark.parametrize("requirement", _requirements(), ids=str)
def test_constraints_pin_each_requirement_inside_its_range(requirement: Requirement):
    pins = _constraints()
    name = re.sub(r"[-_.]+", "-", requirement.name).lower()
    assert name in pins, f"constraints.txt has no version for {requirement.name} (regenerate it from pip freeze)"
    assert requirement.specifier.contains(Version(pins[name]), prereleases=True), (
        f"constraints.txt pins {requirement.name}=={pins[name]}, outside pyproject.toml's {requirement}")


def test_private_internals_sit_under_an_upper_bound():
    """A dependency whose internals the lab reads, and the big ones whose next major release is untested."""
    bounded = {re.sub(r"[-_.]+", "-", r.name).lower(): r for r in _requirements()}
    for name in ("imgui-bundle", "trimesh", "pillow", "moderngl", "glcontext"):
        assert any(s.operator in ("<", "<=", "~=", "==") for s in bounded[name].specifier), (
            f"{bounded[name]} in pyproject.toml has no upper bound")
