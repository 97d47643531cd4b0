"""docs/scenes.md against the schema: every key documented with its default and range, and no other key.

The schema (shading_lab/scene/schema.py) is what the loader checks with, so a key added, renamed or
given a new default or range there must be written in the docs too, and a key the docs describe must exist.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

import pytest

from shading_lab.scene import schema

DOC = Path(__file__).resolve().parent.parent / "docs" / "scenes.md"


def _clean(cell: str) -> str:
    return cell.replace("`", "").replace("−", "-").strip()


def _tables(text: str) -> dict[tuple[str, str], list[dict[str, str]]]:
    """Markdown tables by (## heading, ### heading): each row as {column header: cell}."""
    found: dict[tuple[str, str], list[dict[str, str]]] = {}
    h2 = h3 = ""
    header: list[str] | None = None
    for line in text.splitlines():
        if line.startswith("## "):
            h2, h3, header = line[3:], "", None
        elif line.startswith("### "):
            h3, header = line[4:], None
        elif line.startswith("|"):
            cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
            if header is None:
                header = [_clean(c) for c in cells]
            elif not set("".join(cells)) <= set("-: "):
                found.setdefault((h2, h3), []).append(dict(zip(header, cells)))
        else:
            header = None
    return found


TABLES = _tables(DOC.read_text(encoding="utf-8"))


def _section(h2_part: str, h3_part: str = "") -> list[dict[str, str]]:
    rows = [row for (h2, h3), rs in TABLES.items() if h2_part in h2 and h3_part in h3 and "key" in rs[0]
            for row in rs]
    assert rows, f"docs/scenes.md has no key table under a heading with {h2_part!r} {h3_part!r}"
    return rows


def _plain(value: Any) -> Any:
    return [_plain(v) for v in value] if isinstance(value, (tuple, list)) else value


def _check_default(where: str, key: schema.Key, default: Any, cell: str) -> None:
    if key.doc_default is not None:
        assert _clean(cell) == key.doc_default, f"{where}: the docs give default {cell!r}, not {key.doc_default!r}"
        return
    try:
        written = tomllib.loads(f"v = {_clean(cell)}")["v"]
    except tomllib.TOMLDecodeError:
        pytest.fail(f"{where}: the default {cell!r} in docs/scenes.md is not a value")
    assert written == _plain(default), f"{where}: the docs give default {cell!r}, the loader uses {default!r}"


def _check_range(where: str, kind: schema.Kind, cell: str) -> None:
    for word in kind.doc:
        assert word in _clean(cell), f"{where}: the docs' type {cell!r} does not say {word!r}"


def _check_table(where: str, table: schema.Table, names: tuple[str, ...], rows: list[dict[str, str]],
                 light_type: str = "") -> None:
    documented = {_clean(row["key"]): row for row in rows}
    assert set(documented) == set(names), f"{where}: docs/scenes.md documents {sorted(documented)}, the schema " \
                                          f"has {sorted(names)}"
    for name in names:
        key, row = table.key(name), documented[name]
        _check_default(f"{where} {name}", key, table.default(name), row["default"])
        kind = schema.choice((light_type,)) if name == "type" and light_type else key.kind
        _check_range(f"{where} {name}", kind, row["type"])


@pytest.mark.parametrize("table", [schema.RENDER, schema.CAMERA, schema.AMBIENT, schema.OBJECTS, schema.MATERIAL],
                         ids=lambda t: t.name)
def test_each_table_is_documented_with_defaults_and_ranges(table: schema.Table):
    rows = _section(f"`{table.written}`")
    _check_table(table.written, table, table.names, rows)


@pytest.mark.parametrize("kind", ["directional", "point", "spot"])
def test_each_light_type_is_documented_with_its_keys(kind: str):
    """A spot light's section lists what it adds to a point light's keys (its type row is the point's)."""
    rows = _section("`[[lights]]`", f'type = "{kind}"')
    shown = kind
    if kind == "spot":
        spot_text = DOC.read_text(encoding="utf-8").split('type = "spot"', 1)[1]
        assert "All the keys of a point light" in spot_text.split("|", 1)[0]
        rows, shown = _section("`[[lights]]`", 'type = "point"') + rows, "point"
    _check_table(f'[[lights]] type = "{kind}"', schema.LIGHTS, schema.light_keys(kind), rows, light_type=shown)


def test_every_primitive_parameter_is_documented_with_default_and_range():
    rows = next(rs for (h2, h3), rs in TABLES.items() if h3 == "Primitives")
    documented: dict[tuple[str, str], dict[str, str]] = {}
    primitive = ""
    for row in rows:
        primitive = _clean(row["primitive"]) or primitive
        documented[(primitive, _clean(row["parameter"]))] = row
    expected = {(prim, key.name): key for prim, keys in schema.PRIMITIVE_PARAMS.items() for key in keys}
    assert set(documented) == set(expected)
    for (prim, name), key in expected.items():
        row = documented[(prim, name)]
        _check_default(f"{prim} {name}", key, key.default, row["default"])
        _check_range(f"{prim} {name}", key.kind, row["range"])


def test_the_docs_have_no_key_table_the_schema_does_not_know():
    """Every table of keys in docs/scenes.md belongs to one of the schema's tables."""
    known = [f"`{t.written}`" for t in (*schema.TABLES, schema.MATERIAL)]
    for (h2, h3), rows in TABLES.items():
        if "key" in rows[0]:
            assert any(k in h2 for k in known), f"docs/scenes.md documents keys under {h2!r} {h3!r}"
