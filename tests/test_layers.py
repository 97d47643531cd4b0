"""Layers point one way: data (scene, meshes) -> core (gpu, reference, compare, ...) -> features (figures, errorview,
study) -> front ends (window, notebook, commands, cli, the `shading_lab` facade), and no two modules import each other
through any chain. The command line imports a command only when it is chosen.

Every module's imports are read with `ast`: lazy imports inside functions and `if TYPE_CHECKING:` blocks included,
relative ones resolved, `importlib.import_module("literal")` too, so a new module is checked as soon as it exists.
"""

from __future__ import annotations

import ast
import functools
import subprocess
import sys
from pathlib import Path

import pytest

import shading_lab
from shading_lab.commands import COMMANDS

PACKAGE = Path(shading_lab.__file__).resolve().parent
ROOT = PACKAGE.name

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("data", ("errors", "paths", "safe_files", "modes", "shader_abi", "teapot", "scene", "meshes")),
    ("core", ("atomic_io", "nonfinite", "image", "palette", "features", "glsl_preprocess", "glsl_prune", "glsl_cache",
              "shader_source", "draw_list", "metrics", "budget", "progress", "gpu", "reference", "truth", "numerics",
              "compare", "display", "render_api")),
    ("features", ("figures", "errorview", "study", "exercises")),
    ("window", ("window",)),
    ("notebook", ("notebook",)),
    ("commands", ("commands",)),
    ("cli", ("cli", "")),
)
"""Bottom to top: a module may import its own layer and those below, never one above. Each entry is a module or
package under shading_lab/ ("" is the `shading_lab` facade itself, whose names import lazily). The last four are the
front ends: the window, the notebook (which reuses the window's session and overlays), the commands and the CLI."""


def module_name(path: Path) -> str:
    """shading_lab/gpu/renderer.py -> 'shading_lab.gpu.renderer'; shading_lab/gpu/__init__.py -> 'shading_lab.gpu'."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py")) if "_data" not in p.parts}


@functools.lru_cache(maxsize=None)
def imported_names(source: str, module: str, is_package: bool) -> tuple[tuple[int, str], ...]:
    """(line, absolute dotted name) of everything `source` (the module `module`) imports, wherever the import
    statement is; `from P import x` gives 'P.x' (the module P.x, or the name x of P), and
    `importlib.import_module("...")` with a literal name counts too. Cached on the text: the tests build the graph
    of the same tree several times, and a planted edit changes one module's text."""
    package = module if is_package else module.rpartition(".")[0]
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            out += [(node.lineno, f"{origin}.{alias.name}") for alias in node.names if alias.name != "*"]
            if any(alias.name == "*" for alias in node.names):
                out.append((node.lineno, origin))
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            out.append((node.lineno, node.args[0].value))
    return tuple(out)


def resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The package module `name` reaches: itself, or the module that holds the name (`shading_lab.scene.Scene` ->
    'shading_lab.scene'); None for names outside the package."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph(modules: dict[str, Path] | None = None,
                 sources: dict[str, str] | None = None) -> dict[str, dict[str, int]]:
    """{module: {imported package module: first line}}, self-imports left out."""
    modules = modules if modules is not None else package_modules()
    graph: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        text = sources[name] if sources and name in sources else path.read_text(encoding="utf-8")
        edges: dict[str, int] = {}
        for line, imported in imported_names(text, name, path.name == "__init__.py"):
            target = resolve(imported, modules)
            if target is not None and target != name:
                edges.setdefault(target, line)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted: every import circle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(graph) + 100))
    for v in graph:
        if v not in index:
            visit(v)
    return found


def layer_of(module: str) -> int:
    """The index in LAYERS of the entry that holds `module` (the longest entry that matches)."""
    best, rank = -1, -1
    for i, (_, entries) in enumerate(LAYERS):
        for entry in entries:
            full = f"{ROOT}.{entry}" if entry else ROOT
            if (module == full or (entry and module.startswith(full + "."))) and len(full) > best:
                best, rank = len(full), i
    if rank < 0:
        raise AssertionError(f"{module} is in no layer: add it to LAYERS in tests/test_layers.py")
    return rank


def back_edges(graph: dict[str, dict[str, int]]) -> list[str]:
    """Each import of a layer above the importer's, as 'path:line: module (layer) imports module (layer)'."""
    wrong = []
    for module, edges in sorted(graph.items()):
        for target, line in sorted(edges.items()):
            if layer_of(target) > layer_of(module):
                wrong.append(f"{module}:{line} ({LAYERS[layer_of(module)][0]}) imports {target} "
                             f"({LAYERS[layer_of(target)][0]})")
    return wrong


def test_the_reader_sees_relative_lazy_type_checking_and_importlib_imports() -> None:
    code = ("from ..study import bench\nfrom .. import window\nimport shading_lab.study.scenes\n"
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..cli import main\n"
            "def later():\n    from ..study.stability import eps\n    import importlib\n"
            "    importlib.import_module('shading_lab.window.app')\n")
    found = {m for _, m in imported_names(code, "shading_lab.gpu.renderer", is_package=False)}
    assert found >= {"shading_lab.study.bench", "shading_lab.window", "shading_lab.study.scenes", "shading_lab.cli.main",
                     "shading_lab.study.stability.eps", "shading_lab.window.app"}, found
    in_package = {m for _, m in imported_names("from . import blocks\nfrom .. import modes\n", "shading_lab.gpu",
                                               is_package=True)}
    assert in_package == {"shading_lab.gpu.blocks", "shading_lab.modes"}, in_package


def test_the_graph_finds_a_circle_and_a_back_edge() -> None:
    """The checker itself, on the real tree with one planted import: gpu/renderer.py importing the CLI lazily."""
    modules = package_modules()
    planted = modules["shading_lab.gpu.renderer"].read_text(encoding="utf-8") + (
        "\n\ndef _planted():\n    from ..cli import main\n")
    graph = import_graph(modules, {"shading_lab.gpu.renderer": planted})
    assert any(e.startswith("shading_lab.gpu.renderer:") and e.endswith("imports shading_lab.cli (cli)")
               for e in back_edges(graph)), back_edges(graph)
    pair = {"shading_lab.meshes.build", "shading_lab.meshes.normals"}
    assert not [c for c in cycles(import_graph(modules)) if pair <= set(c)]
    planted = modules["shading_lab.meshes.normals"].read_text(encoding="utf-8") + (
        "\n\ndef _planted():\n    from .build import Mesh\n")
    graph = import_graph(modules, {"shading_lab.meshes.normals": planted})
    assert [c for c in cycles(graph) if pair <= set(c)], cycles(graph)


def test_every_module_is_in_a_layer() -> None:
    for module in package_modules():
        layer_of(module)


def test_no_module_imports_a_layer_above_its_own() -> None:
    wrong = back_edges(import_graph())
    assert not wrong, "layers point one way (LAYERS in tests/test_layers.py):\n" + "\n".join(wrong)


def test_no_import_circles() -> None:
    found = cycles(import_graph())
    assert not found, "modules that import each other, through some chain: " + "; ".join(map(", ".join, found))


def test_no_command_is_imported_by_name_but_by_its_own_parser() -> None:
    """The command table (`shading_lab.commands`) reaches each command only through importlib with a computed name,
    one command at a time; nothing else imports a command module, so building the parser stays cheap."""
    graph = import_graph()
    commands = {m for m in graph if m.startswith(f"{ROOT}.commands.") and m.rpartition(".")[2] in COMMANDS}
    wrong = [f"{m} imports {t}" for m, edges in graph.items() for t in edges if t in commands]
    assert not wrong, wrong


_LOADED = ("import sys; from shading_lab.cli import build_parser; build_parser({chosen!r}); "
           "print(' '.join(sorted(m for m in sys.modules if m.startswith(('shading_lab.study', 'shading_lab.window', "
           "'shading_lab.commands'))) + ['glfw'] * ('glfw' in sys.modules)))")
ALLOWED: dict[str | None, tuple[str, ...]] = {
    None: (),
    "render": ("shading_lab.commands.render_error",),
    "view": ("shading_lab.window", "shading_lab.window.keys", "shading_lab.window.ui_scale"),
    "bench": ("shading_lab.study", "shading_lab.study.bench", "shading_lab.study.scenes"),
    "study": ("shading_lab.study",),
}
"""Beyond a command's own module, what building its parser may import: `render` its --error arguments, `view` lists
its keys in its help and checks `--ui-scale`, `bench` its scenes. No parser imports glfw, the window itself or the
stability study."""


@pytest.mark.parametrize("chosen", [None, *COMMANDS])
def test_building_the_parser_imports_only_the_chosen_command(chosen: str | None) -> None:
    done = subprocess.run([sys.executable, "-c", _LOADED.format(chosen=chosen)], capture_output=True, text=True,
                          check=True)
    loaded = set(done.stdout.split())
    own = {"shading_lab.commands"} | ({f"shading_lab.commands.{chosen}", "shading_lab.commands.common"} if chosen else set())
    extra = loaded - own - set(ALLOWED.get(chosen, ()))
    assert not extra, f"building the parser for {chosen or 'no command'} imported {sorted(extra)}"
