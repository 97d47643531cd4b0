"""Live editing without extra dependencies: poll the modification stamps of the shader folder, the scene
file and its mesh files, and say which group changed.

Polling a handful of files every quarter second costs microseconds and works the same on every
platform and file system (editors that save by renaming included), which an inotify watch does not.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..scene import Scene

POLL_SECONDS = 0.25

Stamp = tuple[int, int] | None


def stamp(path: Path) -> Stamp:
    """(modification time, size) of a file, or None when it cannot be read: what a change is told by."""
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size)


def shader_files(shader_dir: Path) -> list[Path]:
    """Every file under the shader folder (new files count as changes too)."""
    return sorted(p for p in shader_dir.rglob("*") if p.is_file())


def scene_files(scene_path: Path, scene: Scene | None) -> list[Path]:
    """The scene file and the mesh files its objects name."""
    meshes = [o.mesh for o in scene.objects if o.mesh is not None] if scene is not None else []
    return [scene_path, *sorted(set(meshes))]


@dataclass
class Changes:
    """What changed since the last poll."""

    shaders: bool = False
    scene: bool = False
    meshes: bool = False

    def __bool__(self) -> bool:
        return self.shaders or self.scene or self.meshes


@dataclass
class Watcher:
    """Remembers stamps of the watched files; `poll()` reports which group changed since the last call."""

    shader_dir: Path
    scene_path: Path
    _shaders: dict[Path, Stamp] = field(default_factory=dict)
    _scene: dict[Path, Stamp] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._shaders = self._shader_stamps()
        self._scene = {self.scene_path: stamp(self.scene_path)}

    def _shader_stamps(self) -> dict[Path, Stamp]:
        return {p: stamp(p) for p in shader_files(self.shader_dir)}

    def track_scene(self, scene: Scene | None) -> None:
        """Watch the mesh files of the scene now shown (its stamps as they are now)."""
        self._scene = {p: stamp(p) for p in scene_files(self.scene_path, scene)}

    def poll(self) -> Changes:
        shaders = self._shader_stamps()
        scene = {p: stamp(p) for p in self._scene}
        changes = Changes(
            shaders=shaders != self._shaders,
            scene=scene[self.scene_path] != self._scene[self.scene_path],
            meshes=any(scene[p] != self._scene[p] for p in scene if p != self.scene_path),
        )
        self._shaders, self._scene = shaders, scene
        return changes
