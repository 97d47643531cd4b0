"""Scenes built from TOML-shaped dicts, validated as a file in tests/ would be."""

from __future__ import annotations

from pathlib import Path

from shading_lab.scene import Scene, parse_scene

TESTS = Path(__file__).resolve().parents[1]
ROOT = TESTS.parent


def make_scene(data: dict, name: str = "test.toml") -> Scene:
    """A scene from a TOML-shaped dict, validated like a file (mesh paths relative to tests/)."""
    return parse_scene(data, TESTS / name)
