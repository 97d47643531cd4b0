"""Layers point one way: the core never imports the studies, the window or the notebook; the command line imports them
only for the command that is chosen.

The core is every module under shading_lab/ except study/, window/, notebook/, commands/ and cli.py. Its imports are
read with `ast` (lazy imports inside functions included, relative ones resolved), so a new module is
checked as soon as it exists.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import shading_lab
from shading_lab.cli import COMMANDS

PACKAGE = Path(shading_lab.__file__).resolve().parent
UPPER = ("shading_lab.study", "shading_lab.window", "shading_lab.notebook")
"""The layers above the core."""
FRONTS = ("study", "window", "notebook", "commands", "cli.py")
"""What is not core: the two upper layers and the command line in front of them."""


def _package_of(path: Path) -> str:
    """The package a file's relative imports start from: `shading_lab.gpu` for shading_lab/gpu/renderer.py."""
    parts = path.relative_to(PACKAGE.parent).parts
    return ".".join(parts[:-1])


def imported_modules(source: str, package: str) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in `source`, a module of `package`; `from . import x` also
    reads as the module `package.x`, and `importlib.import_module("...")` with a literal name counts too."""
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            out.append((node.lineno, module))
            out += [(node.lineno, f"{module}.{alias.name}") for alias in node.names]
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            out.append((node.lineno, node.args[0].value))
    return out


def imports_of(path: Path) -> list[tuple[int, str]]:
    return imported_modules(path.read_text(encoding="utf-8"), _package_of(path))


def _reaches_upper(module: str) -> bool:
    return any(module == upper or module.startswith(upper + ".") for upper in UPPER)


def core_modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py")
                  if p.relative_to(PACKAGE).parts[0] not in FRONTS and "_data" not in p.parts)


def test_the_reader_sees_relative_lazy_and_importlib_imports() -> None:
    """The checker itself: every way of importing an upper layer below is found."""
    code = ("from ..study import bench\nfrom .. import window\nimport shading_lab.study.scenes\n"
            "def later():\n    from ..study.stability import eps\n    import importlib\n"
            "    importlib.import_module('shading_lab.window.app')\n")
    found = {m for _, m in imported_modules(code, "shading_lab.gpu") if _reaches_upper(m)}
    assert found >= {"shading_lab.study.bench", "shading_lab.window", "shading_lab.study.scenes",
                     "shading_lab.study.stability.eps", "shading_lab.window.app"}, found
    assert not [m for _, m in imported_modules("from . import blocks\nfrom ..frame import Frame\n", "shading_lab.gpu")
                if _reaches_upper(m)]


def test_no_core_module_imports_a_study_or_the_window() -> None:
    modules = core_modules()
    assert PACKAGE / "compare.py" in modules and PACKAGE / "numerics.py" in modules
    wrong = [f"{p.relative_to(PACKAGE.parent)}:{line} imports {module}"
             for p in modules for line, module in imports_of(p) if _reaches_upper(module)]
    assert not wrong, "the core must not import shading_lab.study or shading_lab.window: " + "; ".join(wrong)


def test_cli_imports_no_command_study_or_window_by_name() -> None:
    """cli.py reaches the commands only through importlib with a computed name, one command at a time."""
    names = [m for _, m in imports_of(PACKAGE / "cli.py")]
    assert not [m for m in names if _reaches_upper(m) or m.startswith("shading_lab.commands")], names


_LOADED = ("import sys; from shading_lab.cli import build_parser; build_parser({chosen!r}); "
           "print(' '.join(sorted(m for m in sys.modules if m.startswith(('shading_lab.study', 'shading_lab.window', "
           "'shading_lab.commands'))) + ['glfw'] * ('glfw' in sys.modules)))")
ALLOWED: dict[str | None, tuple[str, ...]] = {
    None: (),
    "view": ("shading_lab.window", "shading_lab.window.keys", "shading_lab.window.ui_scale"),
    "bench": ("shading_lab.study", "shading_lab.study.bench", "shading_lab.study.scenes"),
    "study": ("shading_lab.study",),
}
"""Beyond a command's own module, what building its parser may import: `view` lists its keys in its help and checks `--ui-scale`,
`bench` its scenes. No parser imports glfw, the window itself or the stability study."""


@pytest.mark.parametrize("chosen", [None, *COMMANDS])
def test_building_the_parser_imports_only_the_chosen_command(chosen: str | None) -> None:
    done = subprocess.run([sys.executable, "-c", _LOADED.format(chosen=chosen)], capture_output=True, text=True,
                          check=True)
    loaded = set(done.stdout.split())
    own = {"shading_lab.commands", f"shading_lab.commands.{chosen}", "shading_lab.commands.common"} if chosen else set()
    extra = loaded - own - set(ALLOWED.get(chosen, ()))
    assert not extra, f"building the parser for {chosen or 'no command'} imported {sorted(extra)}"
