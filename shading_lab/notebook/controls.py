"""The viewer's ipywidgets controls, bound to a `Session`: every change goes through `set_view` (toggles) or
`set_value` (scene values, validated by the loader), so a control can set exactly what a key or the scene file
can, and a refused value leaves the session as it was, its message in `message` and the control reset.
"""

from __future__ import annotations

import html
from typing import Any, Callable

import ipywidgets as w

from .. import modes
from ..errors import LabError
from ..scene import LIGHT_TYPES, SPECULAR_MODELS, TERMS
from ..scene.schema import MATERIAL, light_keys
from ..window.controls import NEW_LIGHT, retyped_light
from ..window.session import Session
from ..window.state import MAX_P_STEPS

ALL_LIGHTS = -1
"""The 'lights shown' choice for all of them (ipywidgets options cannot use None reliably)."""
LIGHT_FIELDS: dict[str, tuple[str, ...]] = {kind: light_keys(kind)[1:] for kind in LIGHT_TYPES}
"""The values each light type uses, as the scene file's keys (the schema's, `type` aside)."""
MATERIAL_FIELDS = MATERIAL.names


def _field_text(value: Any) -> str:
    """A number or vector as a text field shows it: '0.5', '1, 0.5, 0.2'."""
    return ", ".join(f"{v:g}" for v in value) if isinstance(value, (list, tuple)) else f"{value:g}"


def _parse(text: str) -> float | list[float]:
    """'0.5' -> 0.5, '1, 0.5, 0.2' -> [1.0, 0.5, 0.2]; a word that is no number stays text for the loader to refuse."""
    parts = [p.strip() for p in text.replace(";", ",").split(",") if p.strip()]
    try:
        numbers = [float(p) for p in parts]
    except ValueError:
        return text  # type: ignore[return-value]
    return numbers[0] if len(numbers) == 1 and "," not in text else numbers


class Controls:
    """Mode, specular variant, terms, p, lights shown, overlays, and the chosen light's and object's values."""

    def __init__(self, session: Session, changed: Callable[[], None]):
        self.session = session
        self._changed = changed
        self._syncing = False
        self.message = w.HTML(layout=w.Layout(max_width="420px"))
        wide = {"style": {"description_width": "90px"}}
        self.mode = w.Dropdown(options=list(modes.names()), description="mode", **wide)
        self.specular = w.Dropdown(options=list(SPECULAR_MODELS), description="specular", **wide)
        self.terms = {t: w.Checkbox(description=t, indent=False, layout=w.Layout(width="auto")) for t in TERMS}
        self.p_steps = w.IntSlider(min=-MAX_P_STEPS, max=MAX_P_STEPS, description="p × 2^k", **wide)
        self.light = w.Dropdown(description="lights shown", **wide)
        self.overlays = {name: w.Checkbox(description=name, indent=False, layout=w.Layout(width="auto"))
                         for name in ("wireframe", "normals", "compare")}
        self.edit_light = w.Dropdown(description="edit light", **wide)
        self.edit_object = w.Dropdown(description="edit object", **wide)
        self.light_type = w.Dropdown(options=list(LIGHT_TYPES), description="light type", **wide)
        self.add = w.Button(description="add light")
        self.duplicate = w.Button(description="duplicate light")
        self.remove = w.Button(description="remove light")
        self.fields: dict[str, w.Text] = {}
        self._light_box, self._object_box = w.VBox(), w.VBox()
        for control, name in ((self.mode, "mode"), (self.specular, "specular"), (self.p_steps, "p_steps")):
            control.observe(lambda c, name=name: self._view(**{name: c["new"]}), names="value")
        for box in self.terms.values():
            box.observe(lambda _: self._view(terms=tuple(t for t, b in self.terms.items() if b.value)), names="value")
        for name, box in self.overlays.items():
            box.observe(lambda c, name=name: self._view(**{name: c["new"]}), names="value")
        self.light.observe(lambda c: self._view(light=None if c["new"] == ALL_LIGHTS else c["new"]), names="value")
        # Not while syncing: setting a dropdown's options there resets its index, which would sync again inside.
        self.edit_light.observe(lambda _: None if self._syncing else self.sync(), names="value")
        self.edit_object.observe(lambda _: None if self._syncing else self.sync(), names="value")
        self.light_type.observe(lambda c: None if self._syncing else self._edit(lambda: self._retype(c["new"])),
                                names="value")
        self.add.on_click(lambda _: self._edit(lambda: self.session.add_light(dict(NEW_LIGHT))))
        self.duplicate.on_click(lambda _: self._edit(lambda: self.session.duplicate_light(self.edit_light.value)))
        self.remove.on_click(lambda _: self._edit(lambda: self.session.remove_light(self.edit_light.value)))
        self.widget = w.VBox([
            self.mode, self.specular, w.HBox(list(self.terms.values())), self.p_steps, self.light,
            w.HBox(list(self.overlays.values())), self.edit_light, self.light_type, self._light_box,
            w.HBox([self.add, self.duplicate, self.remove]), self.edit_object, self._object_box, self.message])
        self.sync()

    # -- changes in -----------------------------------------------------------------------------

    def _view(self, **changes: Any) -> None:
        if not self._syncing:
            self._edit(lambda: self.session.set_view(**changes))

    def _edit(self, change: Callable[[], None]) -> None:
        """Apply one change; a refusal is shown and the controls show the session again."""
        try:
            change()
        except LabError as exc:
            self.say(str(exc), refused=True)
            self.sync()
            return
        self.say("")
        self._changed()

    def _retype(self, kind: str) -> None:
        """The edited light becomes a `kind` light (the window panel's rule: shared keys kept, others defaulted)."""
        key = f"lights[{self.edit_light.value}]"
        self.session.set_value(key, retyped_light(self.session.value(key), kind))

    def _field(self, key: str, label: str) -> w.Text:
        field = self.fields.get(key)
        if field is None:
            field = w.Text(description=label, continuous_update=False, style={"description_width": "90px"})
            field.observe(lambda c, key=key: None if self._syncing else self.set_text(key, c["new"]), names="value")
            self.fields[key] = field
        return field

    def set_text(self, key: str, text: str) -> None:
        """A field's text as the value at `key` (numbers, or a comma-separated vector)."""
        self._edit(lambda: self.session.set_value(key, _parse(text)))

    def say(self, text: str, refused: bool = False) -> None:
        colour = "#b00020" if refused else "inherit"
        self.message.value = f"<pre style='white-space:pre-wrap;color:{colour}'>{html.escape(text)}</pre>" if text \
            else ""

    # -- state out ------------------------------------------------------------------------------

    def sync(self) -> None:
        """Show the session's state in every control, without sending the values back."""
        self._syncing = True
        try:
            s, scene = self.session.state, self.session.edited
            self.mode.value, self.specular.value, self.p_steps.value = s.mode, s.specular, s.p_steps
            for t, box in self.terms.items():
                box.value = t in s.terms
            for name, box in self.overlays.items():
                box.value = getattr(s, name)
            names = [f"{i}: {light.type}" for i, light in enumerate(scene.lights)]
            self.light.options = [("all", ALL_LIGHTS), *((n, i) for i, n in enumerate(names))]
            self.light.value = ALL_LIGHTS if s.light is None else s.light
            self._choose(self.edit_light, names)
            self._choose(self.edit_object, [f"{i}: {o.name or o.primitive or o.mesh.name}"
                                            for i, o in enumerate(scene.objects)])
            self._light_box.children = self._rows("lights", self.edit_light.value, scene.lights,
                                                  lambda light: LIGHT_FIELDS[light.type])
            self._object_box.children = self._rows("objects", self.edit_object.value, scene.objects,
                                                   lambda _: MATERIAL_FIELDS, "material.")
            self.remove.disabled = self.duplicate.disabled = self.light_type.disabled = not scene.lights
            if scene.lights and self.edit_light.value is not None:
                self.light_type.value = scene.lights[self.edit_light.value].type
        finally:
            self._syncing = False

    @staticmethod
    def _choose(dropdown: w.Dropdown, names: list[str]) -> None:
        keep = dropdown.value if isinstance(dropdown.value, int) and dropdown.value < len(names) else 0
        dropdown.options = [(n, i) for i, n in enumerate(names)]
        dropdown.value = keep if names else None

    def _rows(self, table: str, index: int | None, items: tuple, keys: Callable, inner: str = "") -> list[w.Text]:
        if index is None or index >= len(items):
            return []
        entry = self.session.value(f"{table}[{index}]{'.' + inner.rstrip('.') if inner else ''}")
        rows = []
        for name in keys(items[index]):
            field = self._field(f"{table}[{index}].{inner}{name}", name)
            field.value = _field_text(entry[name])
            rows.append(field)
        return rows
