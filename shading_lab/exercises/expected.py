"""What a check expects, which depends only on the exercise: the NumPy reference of each check and of each term
alone, the float32 bound, the region masks, and each catalogue mutant's GPU image. Computed once per exercise
and kept on disk (atomic writes) under $SHADING_LAB_CACHE, else $XDG_CACHE_HOME/shading-lab, else
~/.cache/shading-lab: exercises/<digest of the exercise>/, never once per student.

Mutant images are GPU images of the lab's own (edited) GLSL, rendered in a grading child process like a
submission; their key holds the composed sources, the scene, the mode, the size and the GL renderer string.
The folder's digest also holds the source of the lab code whose results are kept (CODE_FILES), so a changed
reference renderer never reuses old images.

A cache file is written to a temporary name and renamed over its target, without fsync: a reader sees a whole
file or none, and a file a power cut truncated, or whose data does not match its CRC-32, fails to load and is
computed again.
"""

from __future__ import annotations

import hashlib
import tempfile
import threading
from pathlib import Path

import numpy as np

from ..compare import TOLERANCE, Tolerance, channel_max, compare_images, compared_mask
from ..draw_list import DrawList, prepare
from ..errors import LabError
from ..features import features_of
from ..image import to_8bit
from ..paths import SHADER_DIR, cache_root
from ..reference.render import Fragments, ReferenceImage, rasterize_draw_list, render_draw_list_detail
from . import compose
from .arrays import SUFFIX, read_arrays, save_arrays
from .model import Catalogue, Exercise, GradedCheck, Mistake
from .regions import region_masks
from .sandbox import DEFAULT_MEMORY, DEFAULT_TIMEOUT, NOT_RUN, Pending, Worker

PACKAGE = Path(__file__).resolve().parent.parent
CODE_FOLDERS = ("reference", "meshes", "scene", "gpu")
CODE_FILES = tuple(sorted(
    [str(p.relative_to(PACKAGE)) for folder in CODE_FOLDERS for p in (PACKAGE / folder).rglob("*.py")]
    + ["numerics.py", "compare.py", "draw_list.py", "features.py", "modes.py", "image.py", "metrics.py",
       "shader_abi.py", "exercises/regions.py", "exercises/expected.py", "exercises/arrays.py"]))
"""The lab's code whose results the cache keeps (references, bounds, regions, mutant images and verdicts): the
reference renderer, the meshes and scenes it draws, the GPU side that renders the mutants, and the comparison."""
QUICK_EROSION_PX = 2
QUICK_SHARE = 0.05
_MISSING = object()
MUTANT_LOOKAHEAD = 2
"""A failed check's mutant renders are sent with those of this many checks after it (`start_mutants`)."""


def _digest(*parts: object) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else repr(p).encode())
        h.update(b"\0")
    return h.hexdigest()[:24]


def code_digest() -> str:
    return _digest(*[(PACKAGE / name).read_bytes() for name in CODE_FILES])


def scene_digest(gc: GradedCheck) -> str:
    """The scene file and every mesh file it names."""
    scene = gc.check.scene
    parts: list[object] = [gc.check.scene_path.read_bytes()]
    parts += [Path(o.mesh).read_bytes() for o in scene.objects if o.mesh is not None]
    return _digest(*parts)


def tolerance_of(exercise: Exercise) -> Tolerance:
    """compare's tolerance scaled by the exercise's [grading] tolerance factor."""
    f = exercise.tolerance
    return Tolerance(max_abs_diff=int(round(TOLERANCE.max_abs_diff * f)),
                     max_coverage_share=TOLERANCE.max_coverage_share * f, erosion_px=TOLERANCE.erosion_px)


class ExerciseData:
    """The exercise's expectations, computed on first use, shared by every submission (thread-safe)."""

    def __init__(self, exercise: Exercise, catalogue: Catalogue, timeout: float = DEFAULT_TIMEOUT,
                 memory: int = DEFAULT_MEMORY, threads: int | None = None, shaders: Path = SHADER_DIR):
        self.exercise, self.catalogue, self.shaders = exercise, catalogue, shaders
        self.tolerance = tolerance_of(exercise)
        self.mistakes = catalogue.for_exercise(exercise.name)
        self.timeout, self.memory, self.threads = timeout, memory, threads
        self._lock = threading.RLock()
        self._memo: dict[tuple, object] = {}
        self._mutant_worker: Worker | None = None
        self._mutant_sent: dict[tuple, tuple[Worker, Pending]] = {}
        self._scene_digests: dict[GradedCheck, str] = {}
        solution = compose.solution(exercise, shaders).digest()
        self.folder = cache_root() / "exercises" / _digest(exercise.name, solution, exercise.size,
                                                           [scene_digest(gc) for gc in exercise.graded],
                                                           code_digest())
        self._mutant_sources: dict[str, str] = {}
        self.mutant_renders = 0

    # -- the disk cache ------------------------------------------------------------------------------

    def _load(self, name: str) -> dict[str, np.ndarray] | None:
        """A cache file's arrays, or None where it is missing or damaged (cut short, a CRC-32 that does not match,
        a header claiming a shape too big to hold): then it is computed again."""
        try:
            return read_arrays(self.folder / f"{name}{SUFFIX}")
        except (OSError, ValueError, EOFError, MemoryError, OverflowError):
            return None

    def _store(self, name: str, **arrays: np.ndarray) -> None:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            save_arrays(self.folder / f"{name}{SUFFIX}", **arrays)
        except (OSError, LabError):  # an unwritable cache only costs time
            pass

    def _memoized(self, key: tuple, compute):
        known = self._memo.get(key, _MISSING)  # no lock for what is known: another thread may wait on a child
        if known is not _MISSING:
            return known
        with self._lock:
            if key not in self._memo:
                self._memo[key] = compute()
            return self._memo[key]

    # -- draw lists and references ------------------------------------------------------------------------

    def draw_list(self, gc: GradedCheck, terms: tuple[str, ...] | None = None) -> DrawList:
        def compute() -> DrawList:
            scene = gc.check.scene if terms is None else gc.check.scene.with_render(terms=terms)
            return prepare(scene, mode=gc.mode, size=self.exercise.size)

        return self._memoized(("draw list", gc, terms), compute)

    def fragments(self, gc: GradedCheck) -> Fragments:
        """The reference's rasterization of a check: its references (each term alone too), its bound and its
        regions all shade these fragments (the terms change the lighting, never the geometry). Kept until the
        check's references and regions are (`_release_fragments`): a later bound rasterizes it again, for itself."""
        return self._memoized(("fragments", gc), lambda: rasterize_draw_list(self.draw_list(gc)))

    def _release_fragments(self, gc: GradedCheck) -> None:
        """Drop a check's fragments (megabytes at 320x240) once everything a grader shades from them but the
        bound (asked for only by a near miss) is in memory."""
        wanted = [("ref", gc, None), ("regions", gc)] + [("ref", gc, (t,)) for t in self.terms_alone(gc)]
        if all(key in self._memo for key in wanted):
            self._memo.pop(("fragments", gc), None)

    def terms_alone(self, gc: GradedCheck) -> tuple[str, ...]:
        """The terms a failed check renders alone to tell which one is off: none for a one-term scene, and only
        those its program computes (no kd > 0, or ks > 0, anywhere compiles no diffuse, or specular, code: that
        term alone is black for every submission and cannot be the one that is off)."""
        terms = gc.check.scene.render.terms
        if len(terms) < 2:
            return ()

        def computed(term: str) -> bool:
            features = features_of(gc.check.scene.with_render(terms=(term,)))
            return {"ambient": features.ambient, "diffuse": features.diffuse, "specular": features.specular}[term]

        return self._memoized(("terms alone", gc), lambda: tuple(t for t in terms if computed(t)))

    def _key(self, gc: GradedCheck, *more: object) -> str:
        if gc not in self._scene_digests:
            self._scene_digests[gc] = scene_digest(gc)
        return _digest(self._scene_digests[gc], gc.mode, self.exercise.size, *more)

    def reference(self, gc: GradedCheck, terms: tuple[str, ...] | None = None) -> ReferenceImage:
        """The NumPy reference of a check (of some terms alone, with `terms`)."""
        def compute() -> ReferenceImage:
            name = "ref-" + self._key(gc, terms)
            data = self._load(name)
            if data is not None:
                return ReferenceImage(data["image"], data["owner"], data["triangle"])
            ref = render_draw_list_detail(self.draw_list(gc, terms), self.fragments(gc))
            self._store(name, image=ref.image, owner=ref.owner, triangle=ref.triangle)
            return ref

        ref = self._memoized(("ref", gc, terms), compute)
        self._release_fragments(gc)
        return ref

    def bound(self, gc: GradedCheck) -> np.ndarray:
        """numerics' per-pixel float32 bound of the check (what `compare` accepts beyond 2/255)."""
        def compute() -> np.ndarray:
            from ..numerics import expected

            name = "bound-" + self._key(gc)
            data = self._load(name)
            if data is not None:
                return data["bound"]
            # the check's fragments if still kept; else rasterized for this bound alone, not kept again
            bound = expected(self.draw_list(gc), self._memo.get(("fragments", gc))).bound
            self._store(name, bound=bound)
            return bound

        return self._memoized(("bound", gc), compute)

    def regions(self, gc: GradedCheck) -> dict[str, np.ndarray]:
        """regions.region_masks of the check (only a failed check needs them)."""
        def compute() -> dict[str, np.ndarray]:
            name = "regions-" + self._key(gc)
            data = self._load(name)
            if data is not None:
                return dict(zip(data["names"].tolist(), data["masks"]))
            terms = gc.check.scene.render.terms
            specular = self.reference(gc, ("specular",)).image if "specular" in terms else None
            masks = region_masks(self.draw_list(gc), self.fragments(gc), specular)
            self._store(name, names=np.array(list(masks)), masks=np.array(list(masks.values())))
            return masks

        masks = self._memoized(("regions", gc), compute)
        self._release_fragments(gc)
        return masks

    def _interior(self, gc: GradedCheck) -> np.ndarray:
        """Flat indices (row-major, ascending) of the pixels well inside the reference's objects."""
        ref = self.reference(gc)
        return self._memoized(("interior", gc), lambda: np.flatnonzero(
            compared_mask(ref.owner, ref.owner >= 0, QUICK_EROSION_PX)))

    def _eight_bit(self, gc: GradedCheck, expected: ReferenceImage, compute: bool = True) -> np.ndarray | None:
        """to_8bit of an expected image (a reference, a term's, a mutant's), kept beside it: each may be compared
        with many images (None if not kept yet and not `compute`). Kept by identity; the entry holds the image, so
        its id is not reused while kept."""
        kept = self._memo.get(("8-bit", id(expected)))
        if kept is None or kept[0] is not expected:
            if not compute:
                return None
            image8 = to_8bit(expected.image, gc.check.scene.render.gamma)
            image8.flags.writeable = False  # a Comparison and a sheet hold it too
            kept = (expected, image8)
            with self._lock:
                self._memo[("8-bit", id(expected))] = kept
        return kept[1]

    def clearly_differs(self, gc: GradedCheck, image: np.ndarray, coverage: np.ndarray,
                        expected: ReferenceImage) -> bool:
        """True when more than QUICK_SHARE of the pixels well inside the object are over the tolerance: then
        `compare` fails too (its edge band and triangle-edge flips excuse far fewer), so it need not be run."""
        inside = self._interior(gc)
        at = inside[coverage.ravel()[inside] & (expected.owner.ravel()[inside] >= 0)]
        n = len(at)
        if not n:
            return False
        gamma = gc.check.scene.render.gamma
        kept = self._eight_bit(gc, expected, compute=False)
        expected8 = to_8bit(expected.image.reshape(-1, 3)[at], gamma) if kept is None else kept.reshape(-1, 3)[at]
        d = channel_max(np.abs(to_8bit(image.reshape(-1, 3)[at], gamma).astype(np.int16) - expected8))
        return int(np.count_nonzero(d > self.tolerance.max_abs_diff)) > QUICK_SHARE * n

    def matches(self, gc: GradedCheck, image: np.ndarray, coverage: np.ndarray, expected: ReferenceImage,
                bound: bool = False) -> bool:
        """Whether an image matches `expected` (a term's reference, a mutant) within the tolerance, without the
        float32 bound unless `bound` (`expected` is then the check's reference); the clear misses are found without
        a full comparison."""
        if self.clearly_differs(gc, image, coverage, expected):
            return False
        return self.compare(gc, image, coverage, expected, bound=bound).passed

    def compare(self, gc: GradedCheck, image: np.ndarray, coverage: np.ndarray, expected: ReferenceImage,
                bound: bool = True):
        """compare's verdict of a GPU image against `expected`, with the float32 bound where it is the reference.

        The bound (numerics.expected: seven more shadings of the check's fragments and one more render, once per
        check) is asked for only where at most QUICK_SHARE of the compared pixels are over the tolerance: it
        accounts for float32 at a huge exponent or a light exactly at a step, never for a picture that is wrong all
        over."""
        c = compare_images(image, coverage, expected.image, expected.owner, expected.triangle, gc.mode,
                           gc.check.scene.render.gamma, self.tolerance, reference8=self._eight_bit(gc, expected))
        if bound and 0 < c.over_count <= QUICK_SHARE * c.compared_pixels:
            from ..compare import with_derived_bound

            c = with_derived_bound(c, self.draw_list(gc), self.bound(gc))
        return c

    # -- mutants -----------------------------------------------------------------------------------------

    def _mutant_folder(self, mistake: Mistake) -> Path:
        folder = Path(self._tmp_root()) / mistake.id
        if not folder.is_dir():
            compose.mutant(self.exercise, mistake, self.shaders).write(folder)
        return folder

    def _worker(self, folder: Path) -> Worker:
        """The one child that renders every mutant of the exercise (their GLSL is the lab's own)."""
        if self._mutant_worker is None or self._mutant_worker.dead:
            if self._mutant_worker is not None:
                self._mutant_worker.close()
            self._mutant_worker = Worker(folder, self.timeout, self.memory, self.threads)
        return self._mutant_worker

    def _tmp_root(self) -> str:
        if not hasattr(self, "_tmp"):
            self._tmp = tempfile.TemporaryDirectory(prefix="shading-lab-mutants-")
        return self._tmp.name

    def _mutant_digest(self, mistake: Mistake) -> str:
        if mistake.id not in self._mutant_sources:
            self._mutant_sources[mistake.id] = compose.mutant(self.exercise, mistake, self.shaders).digest()
        return self._mutant_sources[mistake.id]

    def _mutant_name(self, gc: GradedCheck, mistake: Mistake, renderer: str) -> str:
        return "mutant-" + self._key(gc, self._mutant_digest(mistake), renderer)

    def start_mutants(self, gc: GradedCheck, renderer: str) -> None:
        """Send the mutants' child (started now if need be) every mutant render of this check and of the
        MUTANT_LOOKAHEAD checks after it that is neither in memory nor on disk: it renders them in the background
        while the caller works (a failed check asks for its mutants soon after, a wrong student fails the next
        checks too). Renders asked for and never collected cost the child's time only."""
        with self._lock:
            graded = list(self.exercise.graded)
            at = graded.index(gc)
            for g in graded[at:at + 1 + MUTANT_LOOKAHEAD]:
                for m in self.mistakes:
                    key = ("mutant", g, m.id, renderer)
                    if key in self._memo or key in self._mutant_sent:
                        continue
                    name = self._mutant_name(g, m, renderer)
                    if not (self.folder / f"{name}{SUFFIX}").is_file():
                        self._mutant_sent[key] = self._send_mutant(g, m)

    def _send_mutant(self, gc: GradedCheck, mistake: Mistake) -> tuple[Worker, Pending]:
        folder = self._mutant_folder(mistake)
        worker = self._worker(folder)
        return worker, worker.send(gc.check.scene_path, gc.mode, self.exercise.size, shaders=folder)

    def mutants(self, gc: GradedCheck, mistakes: list[Mistake], renderer: str) -> dict[str, ReferenceImage | None]:
        """Each mistake's mutant GPU image of a check as a ReferenceImage (owner from its coverage), or None when
        the mutant does not render or looks like the solution there (it cannot be told apart in this check).
        Those not cached are sent to the child together (unless `start_mutants`
        sent them already) and compared as their images come back. A render that does not come back (its child
        died) gives None and is not kept: the next submission tries again with a fresh child; one queued behind it
        ("not run") is sent again to a fresh child."""
        with self._lock:
            out: dict[str, ReferenceImage | None] = {}
            sent: list[tuple[Mistake, str, Worker, Pending]] = []
            for m in mistakes:
                key = ("mutant", gc, m.id, renderer)
                if key in self._memo:
                    out[m.id] = self._memo[key]
                    continue
                name = self._mutant_name(gc, m, renderer)
                if key in self._mutant_sent:
                    sent.append((m, name, *self._mutant_sent.pop(key)))
                    continue
                data = self._load(name)
                if data is not None:
                    out[m.id] = self._memo[key] = self._as_reference(gc, data)
                    continue
                sent.append((m, name, *self._send_mutant(gc, m)))
            for m, name, worker, pending in sent:
                rendered = worker.receive(pending)
                if rendered.status == NOT_RUN:
                    worker, pending = self._send_mutant(gc, m)
                    rendered = worker.receive(pending)
                self.mutant_renders += 1
                if rendered.status != "ok":
                    out[m.id] = None
                    continue
                ref = self.reference(gc)
                same = self.matches(gc, rendered.image, rendered.coverage, ref, bound=True)
                data = {"image": rendered.image, "coverage": rendered.coverage, "same": np.array(same)}
                self._store(name, **data)
                out[m.id] = self._memo[("mutant", gc, m.id, renderer)] = self._as_reference(gc, data)
            return out

    def _as_reference(self, gc: GradedCheck, data: dict[str, np.ndarray]) -> ReferenceImage | None:
        if bool(data["same"]):
            return None
        ref = self.reference(gc)
        owner = np.where(data["coverage"], np.maximum(ref.owner, 0), -1)
        return ReferenceImage(data["image"].astype(np.float64), owner, ref.triangle)

    def close(self) -> None:
        self._mutant_sent.clear()
        if self._mutant_worker is not None:
            self._mutant_worker.close()
            self._mutant_worker = None
        if hasattr(self, "_tmp"):
            self._tmp.cleanup()
            del self._tmp


__all__ = ["ExerciseData", "cache_root", "tolerance_of"]
