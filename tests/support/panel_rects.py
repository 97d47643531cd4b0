"""`shading-lab view` with the panel's rectangles written to a JSON file whenever they change, for the window tests
that click through the panel:

    python tests/support/panel_rects.py RECTS.json view SCENE [ARGS]

The window is the lab's own; only its `Gui` is replaced, by a subclass that records where each control was drawn
(its ImGui id path and label: "mode", "objects[0] p", "objects[0] p typed"; "message" for the panel's refusal;
a slider's frame without its label as "... frame", "objects[0] p frame": where a press sets the value) and writes
those with "panel", "hud", "text input" (while a field has the keyboard), "notice N" for each on-screen message and
"notice texts" their [kind, text] ("pinned notices" those that stay until their cause is fixed), in window
units.
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

WIDGETS = frozenset({"button", "checkbox", "color_edit3", "combo", "drag_float", "drag_float3", "input_float",
                     "slider_float"})


class RecordingImgui:
    """The imgui module as Controls uses it, noting each widget's rectangle under its id path and label."""

    def __init__(self, imgui, rects: dict):
        self._imgui, self._rects, self._ids = imgui, rects, []

    def __getattr__(self, name: str):
        attr = getattr(self._imgui, name)
        if name == "push_id":
            def push_id(id_, *args):
                self._ids.append(str(id_))
                return attr(id_, *args)
            return push_id
        if name == "pop_id":
            def pop_id():
                self._ids.pop()
                return attr()
            return pop_id
        if name in WIDGETS or name == "text_colored":
            def widget(*args, **kwargs):
                imgui = self._imgui
                corner, width = imgui.get_cursor_screen_pos(), imgui.calc_item_width()
                result = attr(*args, **kwargs)
                label = "message" if name == "text_colored" else str(args[0])
                lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
                self._rects[" ".join([*self._ids, label])] = (lo.x, lo.y, hi.x, hi.y)
                if name == "slider_float":
                    frame = (corner.x, corner.y, corner.x + width, corner.y + imgui.get_frame_height())
                    self._rects[" ".join([*self._ids, label, "frame"])] = frame
                return result
            return widget
        return attr


def recording_gui(path: Path):
    from shading_lab.window.gui import Gui

    class RecordingGui(Gui):
        """The window's Gui, writing the rectangles of the frame just built to `path` when they changed."""

        def __init__(self, ctx, *args, **kwargs):
            super().__init__(ctx, *args, **kwargs)
            self.widgets: dict = {}
            self.written: dict | None = None
            self.controls.imgui = RecordingImgui(self.controls.imgui, self.widgets)

        def frame(self, *args, **kwargs) -> bool:
            self.widgets.clear()
            changed = super().frame(*args, **kwargs)
            rects = {**self.controls.rects, **self.widgets} if self.panel else {}
            if self.hud_rect is not None:
                rects["hud"] = self.hud_rect
            for i, rect in enumerate(self.notice_rects):
                rects[f"notice {i}"] = rect
            if self.notices:
                rects["notice texts"] = self.notices
                session = args[0] if args else kwargs["session"]
                rects["pinned notices"] = [[n.kind, n.text] for n in session.notices.live() if math.isinf(n.until)]
            if self.wants_keyboard():
                rects["text input"] = (0.0, 0.0, 0.0, 0.0)
            if rects != self.written:
                part = path.with_name(path.name + ".part")
                part.write_text(json.dumps(rects))
                os.replace(part, path)
                self.written = rects
            return changed

    return RecordingGui


def main() -> int:
    import shading_lab.window.gui as gui
    from shading_lab.cli import main as cli

    path, argv = Path(sys.argv[1]), sys.argv[2:]
    gui.Gui = recording_gui(path)
    return cli(argv)


if __name__ == "__main__":
    sys.exit(main())
