"""Live editing for the window: the scene, its meshes and the shaders are reloaded when they change (or on R),
into fresh objects that replace the running ones only if they build, so an error keeps the last good
picture while its message (mapped to file:line) is told once (`Session.notify`: the first error's file:line on
screen, the whole log printed)."""

from __future__ import annotations

from .. import modes
from ..errors import LabError, ShaderError, format_error
from ..features import Features, features_of
from ..gpu.renderer import Renderer
from .glfw_window import glfw
from .notices import shader_error_line
from .overlay import Overlay
from .state import ViewState


class LiveEditing:
    """The reloading half of `View` (a mixin: it reads and replaces the view's session, renderer and overlay)."""

    def _report(self, exc: LabError, keeping: str, pin: str | None = None) -> None:
        """Tell an error once (`Session.notify`); a shader error, and a scene error given `pin`, stays on screen
        until the file builds again (`_reload_shaders`, `_reload_scene` unpin it)."""
        text = format_error(exc)
        if text != self._last_error:
            line = shader_error_line(str(exc)) if isinstance(exc, ShaderError) else " ".join(str(exc).split())
            self.session.notify(f"{line} (keeping {keeping})", "error",
                                f"{text}\nshading-lab: view: keeping {keeping}; it reloads when the file is fixed.",
                                pin or ("shader" if isinstance(exc, ShaderError) else None))
            self._last_error = text

    def reload(self) -> None:
        """R: read the scene, its meshes and the shaders again, changed or not."""
        self._reload_scene(fresh_meshes=True)
        self._reload_shaders()

    def _reload_scene(self, fresh_meshes: bool) -> None:
        old = self.session.file_scene
        try:
            new, dropped = self.session.reload_file(self.scene_path, self.load, fresh_meshes)
        except LabError as exc:
            self._report(exc, "the last good scene", pin="scene")
            return
        self.session.notices.unpin("scene")
        self.watcher.track_scene(new)
        if self.size_override is None and new.render.size != old.render.size:
            glfw.set_window_size(self.window, *new.render.size)
        self._last_error = ""
        self._dirty = True
        self.session.notify(f"reloaded {self.scene_path.name}", "info",
                            f"shading-lab: view: reloaded {self.scene_path}")
        if dropped:
            self.session.notify(dropped, "refused")

    def _programs_needed(self, state: ViewState) -> list[tuple[str, Features]]:
        """(mode, features) of every program a state draws with, as `Renderer.program` takes them."""
        features = features_of(self.session.shown(state))
        return [(m, features) for m in (modes.names() if state.compare else (state.mode,))]

    def _reload_shaders(self) -> None:
        fresh = Renderer(ctx=self.ctx, shader_dir=self.shader_dir)
        try:
            for mode, features in self._programs_needed(self.state):
                fresh.program(mode, features)
        except ShaderError as exc:
            fresh.release()
            self._report(exc, "the last good program")
            self.renderer.forget_failures()
        else:
            self.renderer.release()
            self.renderer = fresh
            self._last_error = ""
            self.session.notices.unpin("shader")
            self.session.notify(f"reloaded the shaders from {self.shader_dir.name}/", "info",
                                f"shading-lab: view: reloaded shaders from {self.shader_dir}")
        self._build_overlay()
        self._dirty = True

    def _build_overlay(self) -> None:
        try:
            fresh = Overlay(self.ctx, self.shader_dir)
        except ShaderError as exc:
            self._report(exc, "the last good overlay programs" if self.overlay else "the window without overlays")
            return
        if self.overlay is not None:
            self.overlay.release()
        self.overlay = fresh

    def poll_files(self) -> None:
        changes = self.watcher.poll()
        if changes.scene or changes.meshes:
            self._reload_scene(fresh_meshes=bool(changes.meshes))
        if changes.shaders:
            self._reload_shaders()
