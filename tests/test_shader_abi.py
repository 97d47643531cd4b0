"""The shader ABI (`shading_lab/shader_abi.py`) against the GLSL in shaders/, without GL: every uniform block has one
binding point of its own, its std140 members are declared as the shader declares them, and no other module of the
package hands out a binding number (two blocks once shared binding 5 when the numbers lived in five modules)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from shading_lab import shader_abi
from shading_lab.paths import SHADER_DIR

PACKAGE = Path(shader_abi.__file__).resolve().parent
BLOCK = re.compile(r"layout\s*\(\s*std140\s*\)\s*uniform\s+(\w+)\s*\{(.*?)\}\s*;", re.S)
MEMBERS = {"Camera": shader_abi.CAMERA, "Object": shader_abi.OBJECT, "Surface": shader_abi.SURFACE,
           "ErrorView": shader_abi.ERROR_VIEW, "Panel": shader_abi.PANEL, "Placement": shader_abi.PLACEMENT}
"""The blocks of fixed layout (Lights holds arrays sized by the feature set; test_blocks checks it against GL)."""


def declared_blocks() -> dict[str, list[tuple[str, str]]]:
    """{block name: [(member, type), ...]} for every std140 block in shaders/, comments removed."""
    blocks: dict[str, list[tuple[str, str]]] = {}
    for path in sorted(SHADER_DIR.iterdir()):
        text = re.sub(r"//[^\n]*|/\*.*?\*/", "", path.read_text(encoding="utf-8"), flags=re.S)
        for name, body in BLOCK.findall(text):
            members = [(m.group(2), m.group(1)) for m in re.finditer(r"(\w+)\s+(\w+)\s*(?:\[[^\]]*\])?\s*;", body)]
            assert blocks.get(name, members) == members, f"{path.name}: block {name} declared differently elsewhere"
            blocks[name] = members
    return blocks


def test_every_block_has_a_binding_of_its_own() -> None:
    blocks = declared_blocks()
    assert set(blocks) == set(shader_abi.BINDINGS), (sorted(blocks), sorted(shader_abi.BINDINGS))
    numbers = list(shader_abi.BINDINGS.values())
    assert len(set(numbers)) == len(numbers), f"two blocks share a binding point: {shader_abi.BINDINGS}"


@pytest.mark.parametrize("block", sorted(MEMBERS))
def test_members_are_the_shaders(block: str) -> None:
    assert [(name, kind) for name, kind in MEMBERS[block]] == declared_blocks()[block]


def literal_bindings(source: str) -> list[int]:
    """Lines where `source` gives a binding point a number of its own: `X_BINDING = 3`, `block.binding = 3` or
    `buffer.bind_to_uniform_block(3)`."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, int):
            for target in node.targets:
                named = target.id if isinstance(target, ast.Name) else target.attr if isinstance(target, ast.Attribute) \
                    else ""
                if named.upper().endswith("BINDING"):
                    lines.append(node.lineno)
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
              and node.func.attr == "bind_to_uniform_block" and node.args and isinstance(node.args[0], ast.Constant)):
            lines.append(node.lineno)
    return lines


def test_only_the_abi_numbers_the_bindings() -> None:
    assert literal_bindings("PANEL_BINDING = 5\nprog['Panel'].binding = 5\nbuf.bind_to_uniform_block(5)\n") == [1, 2, 3]
    found = [f"{p.relative_to(PACKAGE.parent)}:{line}" for p in sorted(PACKAGE.rglob("*.py"))
             if p.name != "shader_abi.py" for line in literal_bindings(p.read_text(encoding="utf-8"))]
    assert not found, "binding points are shader_abi.BINDINGS' alone: " + ", ".join(found)
