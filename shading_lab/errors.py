"""The one error type for user mistakes: caught once by the CLI and printed as a paragraph."""

from __future__ import annotations


class LabError(Exception):
    """A mistake in the user's input or environment (scene, mesh, shader, GL stack), with a readable message."""


class SceneError(LabError):
    """A scene file that cannot be used as written."""


class MeshError(LabError):
    """A mesh file or primitive that cannot be turned into triangles."""


class ShaderError(LabError):
    """GLSL that does not compile or link, with the message mapped to file:line."""


class ArgumentError(LabError, ValueError):
    """A Python API argument of the wrong type or out of range (`render(size=(0, 0))`, `specular="nope"`)."""


class BudgetError(LabError):
    """A request that would need more memory or triangles than the lab allows itself (`shading_lab.budget`)."""


class ContextError(LabError):
    """No usable OpenGL 3.3 context (EGL, OSMesa or a window)."""


class ForkError(ContextError):
    """A GL context or driver used in a process forked after the driver had started (it would hang)."""


class LabWarning(UserWarning):
    """Something the user should hear about while the work goes on; the CLI prints it as `shading-lab: PREFIX: …`."""

    prefix = "warning"


class MeshWarning(LabWarning):
    """A mesh that cannot be drawn as asked and is drawn another way (e.g. `normals = "file"` on a file without)."""


class MeshReport(LabWarning):
    """A mesh's hygiene report, told once per mesh when it holds news (what was repaired or looks suspicious)."""

    prefix = "mesh hygiene"


class SceneWarning(LabWarning):
    """A scene that loads but may not show what was meant (a coefficient above 1, no objects, ...).

    The message is one sentence naming the file, line and key ("FILE, line N: key 'K': ...").
    """
