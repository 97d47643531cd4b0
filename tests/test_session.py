"""The viewing session shared by the window and the notebook viewer: key actions, camera, validated edits."""

from __future__ import annotations

from pathlib import Path

import pytest

from shading_lab.errors import SceneError
from shading_lab.scene import load_scene
from shading_lab.scene.edit import to_data
from shading_lab.window.session import Session

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def session() -> Session:
    return Session(load_scene(ROOT / "scenes" / "spotlight.toml"))


def test_actions_are_the_key_tables_state_changes(session: Session) -> None:
    from shading_lab.window.keys import bindings

    window_only = {"reload", "screenshot", "help", "quit", "save_scene", "toggle_panel", "toggle_hud", "toggle_markers",
                   "ui_larger", "ui_smaller", "flip_solution"}
    assert {b.action for b in bindings()} - window_only <= set(session.actions())
    assert session.do("mode_flat") and session.state.mode == "flat"
    assert not session.do("mode_flat")
    with pytest.raises(KeyError):
        session.do("no_such_action")


def test_set_value_is_validated_and_a_refused_value_changes_nothing(session: Session) -> None:
    session.set_value("objects[0].material.shininess", 10)
    assert session.shown().objects[0].material.shininess == 10
    before = (session.edited, dict(session.edits), session.state)
    for key, value in [("objects[0].material.shininess", -1), ("lights[9].color", [1, 1, 1]),
                       ("objects[0].material.kd", "red"), ("camera.fov_y", 500)]:
        with pytest.raises(SceneError, match="viewer's controls"):
            session.set_value(key, value)
        assert (session.edited, session.edits, session.state) == before


def test_lights_can_be_added_duplicated_and_removed(session: Session) -> None:
    n = len(session.edited.lights)
    session.add_light({"type": "directional", "direction": [0, -1, 0], "color": [1, 0, 0]})
    assert len(session.shown().lights) == n + 1 and session.state.light_count == n + 1
    session.duplicate_light(0)
    assert session.edited.lights[1] == session.edited.lights[0]
    session.set_view(light=n + 1)
    session.remove_light(n + 1)
    assert session.state.light is None and len(session.edited.lights) == n + 1
    with pytest.raises(SceneError):
        session.add_light({"type": "lamp"})


def test_camera_moves_and_resets(session: Session) -> None:
    start = session.camera
    session.orbit(40, 10)
    session.zoom(2)
    assert session.camera != start
    session.set_value("camera.fov_y", 30)
    assert session.shown().camera.fov_y == 30
    session.reset_camera()
    assert session.camera == start


def test_saved_scene_loads_back_to_what_is_shown(session: Session, tmp_path: Path) -> None:
    session.add_light({"type": "point", "position": [1.0, 2.0, 3.0]})
    session.do("double_p")
    session.do("toggle_blinn")
    session.do("next_light")
    session.set_value("ambient.color", [0.2, 0.1, 0.0])
    saved = session.saved()
    assert saved.lights == (session.edited.lights[0],), "L shows the first light alone: the file holds it only"
    assert "light 1 of 2 was shown alone" in session.saved_note()
    assert to_data(saved) == to_data(session.shown()), "the file would not draw the picture on screen"
    assert saved.render.specular == "blinn"
    assert saved.objects[0].material.shininess == 2 * session.edited.objects[0].material.shininess
    assert to_data(saved)["ambient"]["color"] == [0.2, 0.1, 0.0]
    session.set_view(light=None)
    assert session.saved().lights == session.edited.lights and session.saved_note() is None


def test_reload_reapplies_edits_or_drops_them_with_a_message(session: Session) -> None:
    session.set_value("objects[0].material.shininess", 7)
    assert session.reload(session.file_scene) is None
    assert session.edited.objects[0].material.shininess == 7
    session.set_value("lights[0].color", [0, 1, 0])
    message = session.reload(session.file_scene.with_values({"lights": []}))
    assert message is not None and "dropped" in message
    assert session.edits == {} and session.state.light_count == 0
