"""Live reloading for the window: the scene, its meshes and the shaders are read again when they change (or on R),
into fresh objects that replace the running ones only if they build, so an error keeps the last good picture
while its message (mapped to file:line) is told once (`Session.notify`: the first error's file:line on screen, the
whole log printed)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from .. import modes
from ..errors import LabError, ShaderError, format_error
from ..features import Features, features_of
from ..gpu.renderer import Renderer
from ..scene import Scene
from .draw import Drawers
from .notices import shader_error_line
from .session import Session
from .state import ViewState
from .watch import Watcher


class Reporter:
    """Tells a user's mistake once (`session.notify`: on screen and printed as its one paragraph): the same
    message again (every frame of a broken shader) stays quiet until `clear()` (a reload that worked). A shader
    error, and a scene error given `pin`, stays on screen until the file builds again."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.last = ""

    def report(self, exc: LabError, keeping: str, pin: str | None = None) -> None:
        text = format_error(exc)
        if text != self.last:
            line = shader_error_line(str(exc)) if isinstance(exc, ShaderError) else " ".join(str(exc).split())
            self.session.notify(f"{line} (keeping {keeping})", "error",
                                f"{text}\nshading-lab: view: keeping {keeping}; it reloads when the file is fixed.",
                                pin or ("shader" if isinstance(exc, ShaderError) else None))
            self.last = text

    def clear(self) -> None:
        self.last = ""


def programs_needed(session: Session, state: ViewState) -> list[tuple[str, Features]]:
    """(mode, features) of every program a state draws with, as `Renderer.program` takes them."""
    features = features_of(session.shown(state))
    return [(m, features) for m in (modes.names() if state.compare else (state.mode,))]


class Reloader:
    """Watches the scene file, its meshes and the shader folder, and reloads what changed into `session` and
    `drawers`. `changed()` is called when something new is to be drawn; `resize(size)` when the file's image
    size changed and the window follows it (None: the window keeps its size)."""

    def __init__(self, session: Session, drawers: Drawers, scene_path: Path, loader: Callable[[Path], Scene],
                 reporter: Reporter, changed: Callable[[], None],
                 resize: Callable[[tuple[int, int]], None] | None = None):
        self.session, self.drawers, self.scene_path, self.load = session, drawers, scene_path, loader
        self.reporter, self.changed, self.resize = reporter, changed, resize
        self.watcher = Watcher(drawers.shader_dir, scene_path)
        self.watcher.track_scene(session.file_scene)

    def reload(self) -> None:
        """R: read the scene, its meshes and the shaders again, changed or not."""
        self.reload_scene(fresh_meshes=True)
        self.reload_shaders()

    def switch_shaders(self, folder: Path) -> bool:
        """Draw with the shader folder `folder` from now on (watched from now on), through `reload_shaders`."""
        self.drawers.shader_dir = folder
        self.watcher = Watcher(folder, self.scene_path)
        self.watcher.track_scene(self.session.file_scene)
        return self.reload_shaders()

    def poll_files(self) -> None:
        changes = self.watcher.poll()
        if changes.scene or changes.meshes:
            self.reload_scene(fresh_meshes=bool(changes.meshes))
        if changes.shaders:
            self.reload_shaders()

    def reload_scene(self, fresh_meshes: bool) -> None:
        old = self.session.file_scene
        try:
            new, dropped = self.session.reload_file(self.scene_path, self.load, fresh_meshes)
        except LabError as exc:
            self.reporter.report(exc, "the last good scene", pin="scene")
            return
        self.session.notices.unpin("scene")
        self.watcher.track_scene(new)
        if self.resize is not None and new.render.size != old.render.size:
            self.resize(new.render.size)
        self.reporter.clear()
        self.changed()
        self.session.notify(f"reloaded {self.scene_path.name}", "info", f"shading-lab: view: reloaded {self.scene_path}")
        if dropped:
            self.session.notify(dropped, "refused")

    def reload_shaders(self) -> bool:
        """Compile the programs from `drawers.shader_dir`; True when they built (else the last good ones stay)."""
        drawers = self.drawers
        fresh = Renderer(ctx=drawers.ctx, shader_dir=drawers.shader_dir, resources=drawers.resources)
        try:
            for mode, features in programs_needed(self.session, self.session.state):
                fresh.program(mode, features)
        except ShaderError as exc:
            fresh.release()
            self.reporter.report(exc, "the last good program")
            drawers.renderer.forget_failures()
            built = False
        else:
            built = True
            drawers.replace_renderer(fresh)
            drawers.edited = True
            self.reporter.clear()
            self.session.notices.unpin("shader")
            self.session.notify(f"reloaded the shaders from {Path(drawers.shader_dir).name}/", "info",
                                f"shading-lab: view: reloaded shaders from {drawers.shader_dir}")
        self.build_overlays()
        self.changed()
        return built

    def build_overlays(self) -> None:
        had = self.drawers.overlay is not None
        error = self.drawers.build_overlays()
        if error is not None:
            self.reporter.report(error, "the last good overlay programs" if had else "the window without overlays")
