"""The window's key and mouse bindings, as one table: printed by `H`, in `view --help` and in docs/window.md.

Keys are named as glfw names them without the `KEY_` prefix (`"LEFT_BRACKET"`), with `CONTROL+` in front
for a key pressed with Ctrl (`"CONTROL+S"`), so this module needs no glfw and the table can be read and
tested anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import modes


@dataclass(frozen=True)
class Binding:
    """One row of the table: the glfw key names, how the key is written for people, the action's name."""

    keys: tuple[str, ...]
    label: str
    action: str
    help: str


_AFTER_MODES: tuple[Binding, ...] = (
    Binding(("B",), "B", "toggle_blinn", "specular term: Phong (e·r) ↔ Blinn-Phong (n·h)"),
    Binding(("A",), "A", "toggle_ambient", "ambient term on/off"),
    Binding(("D",), "D", "toggle_diffuse", "diffuse term on/off"),
    Binding(("S",), "S", "toggle_specular", "specular term on/off"),
    Binding(("LEFT_BRACKET",), "[", "halve_p", "halve the exponent p of every material"),
    Binding(("RIGHT_BRACKET",), "]", "double_p", "double the exponent p of every material"),
    Binding(("L",), "L", "next_light", "active light: all, then each one alone"),
    Binding(("W",), "W", "toggle_wireframe", "wireframe overlay"),
    Binding(("N",), "N", "toggle_normals", "draw the normals in use (face normals in flat mode, vertex normals otherwise)"),
    Binding(("C",), "C", "toggle_compare", "comparison view: the four modes side by side (2 × 2), same camera"),
    Binding(("E",), "E", "cycle_error", "error view: off → against the exact surface → against Phong → against the "
            "float64 reference (computed when the view stops changing) → off; colour bar, RMSE and max on screen"),
    Binding(("R",), "R", "reload", "reload shaders, scene and meshes now"),
    Binding(("P",), "P", "screenshot", "save the window's frame (without the panel and HUD) as a new numbered PNG "
            "in the current folder, the shown scene in its PNG text"),
    Binding(("CONTROL+S",), "Ctrl+S", "save_scene", "save what is shown as a new scene file NAME-edited-N.toml beside "
            "the scene"),
    Binding(("X",), "X", "flip_solution", "with --exercise: flip between your program and the exercise's solution "
            "(the notice says which is shown)"),
    Binding(("HOME",), "Home", "reset_camera", "reset the camera to the scene file's"),
    Binding(("G",), "G", "toggle_panel", "show or hide the control panel"),
    Binding(("I",), "I", "toggle_hud", "show or hide the HUD line (mode, variant, p, terms, light, triangles, fps) "
            "and the comparison view's labels"),
    Binding(("M",), "M", "toggle_markers", "light markers: point and spot positions, spot and directional "
            "directions, an arrow at the view's edge for a light off screen; drag a ring to move its light, a "
            "directional arrow's tail to turn it"),
    Binding(("EQUAL",), "=", "ui_larger", "larger panel, HUD, labels and messages (the UI scale × 1.19; "
            "--ui-scale sets it at the start)"),
    Binding(("MINUS",), "-", "ui_smaller", "smaller panel, HUD, labels and messages (the UI scale ÷ 1.19)"),
    Binding(("H",), "H", "help", "print this table"),
    Binding(("ESCAPE", "Q"), "Esc, Q", "quit", "quit"),
)


def bindings() -> tuple[Binding, ...]:
    """The whole table: one key per registered mode (its entry's key and words), Tab, then the fixed keys."""
    registry = modes.REGISTRY
    per_mode = tuple(Binding((m.key,), m.key, f"mode_{m.name}", m.key_help) for m in registry)
    order = " → ".join(m.term for m in registry)
    return (*per_mode, Binding(("TAB",), "Tab", "next_mode", f"next mode ({order})"), *_AFTER_MODES)


MOUSE: tuple[tuple[str, str], ...] = (
    ("left drag", "orbit the camera around its target"),
    ("right drag", "pan (move camera and target together)"),
    ("wheel", "zoom (move the camera towards or away from the target)"),
)

REPEATING: frozenset[str] = frozenset({"halve_p", "double_p", "next_mode", "next_light", "ui_larger", "ui_smaller"})
"""Actions that repeat while their key is held down."""


CONTROL = "CONTROL+"


def split_key(name: str) -> tuple[str, bool]:
    """'CONTROL+S' -> ('S', True): the glfw key name and whether Ctrl is part of the binding."""
    return (name[len(CONTROL):], True) if name.startswith(CONTROL) else (name, False)


def action_for_key() -> dict[str, str]:
    """glfw key name (with `CONTROL+` for Ctrl) → action name; a key bound twice is a mistake in the table."""
    table: dict[str, str] = {}
    for binding in bindings():
        for key in binding.keys:
            if key in table:
                raise ValueError(f"key {key} is bound to both {table[key]} and {binding.action}")
            table[key] = binding.action
    return table


def help_text() -> str:
    """The table as plain text, for `H` and `--help`."""
    rows = [(b.label, b.help) for b in bindings()] + list(MOUSE)
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"  {label:<{width}}  {text}" for label, text in rows)


def markdown_table() -> str:
    """The table as Markdown, as docs/window.md holds it."""
    lines = ["| key | action |", "|---|---|"]
    for b in bindings():
        label = " / ".join(f"`{k.strip()}`" for k in b.label.split(","))
        lines.append(f"| {label} | {b.help} |")
    lines += [f"| {label} | {text} |" for label, text in MOUSE]
    return "\n".join(lines)
