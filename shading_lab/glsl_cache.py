"""Composed GLSL kept on disk between processes, so a cold `render` reads its program's text instead of parsing
and pruning its files again (the composition and its modules are 8-10 ms of a 250-300 ms start).

`shader_source.stage_sources` keeps the shipped folder's programs here. An entry is found by what composition
is given (the stage files, the folder, the defines) and the version of the composing code, and holds each
stage's text with the files it read and their whole text. It is used only while every one of those files still
holds exactly that text, so an edited shader or include is composed afresh. Only programs whose files all lie
directly in their folder are kept: there an `#include` resolves to the same file whatever else the folder gains
(a nested folder could gain a file that shadows one). Entries live in `paths.cache_root()`/glsl, at most
MAX_ENTRIES of them. A folder that cannot be written, or an entry that does not read, is passed over without a
word: the cache only ever saves time, and composition's own errors are never kept.
"""

from __future__ import annotations

import functools
import json
import zlib
from pathlib import Path

from .atomic_io import atomic_write
from .errors import LabError
from .paths import cache_root
from .safe_files import UnusableFile, read_regular

FORMAT = 1
MAX_ENTRIES = 64
"""Entries kept (about 10 KB each): the shipped programs of the modes and feature sets a user draws, and those of an
older lab until they age out."""
MAX_ENTRY_BYTES = 4 << 20
COMPOSERS = ("shader_source.py", "glsl_preprocess.py", "glsl_prune.py")
"""The modules whose rules make the text: an entry made by other versions of them is not used."""


def folder() -> Path:
    """Where entries live."""
    return cache_root() / "glsl"


@functools.cache
def _composers() -> tuple[tuple[str, int], ...]:
    """Each composing module's name and its bytes' CRC-32, read once a process."""
    here = Path(__file__).parent
    return tuple((name, zlib.crc32((here / name).read_bytes())) for name in COMPOSERS)


def _key(files: dict[str, str], shader_dir: Path, defines: dict[str, int | bool]) -> str:
    return json.dumps([FORMAT, _composers(), str(Path(shader_dir).resolve()), sorted(files.items()),
                       [[k, int(v)] for k, v in defines.items()]])


def _entry(key: str, where: Path) -> Path:
    data = key.encode()
    return where / f"{zlib.crc32(data):08x}{zlib.adler32(data):08x}.json"


def load(files: dict[str, str], shader_dir: Path, defines: dict[str, int | bool], limit: int
         ) -> dict[str, tuple[str, tuple[Path, ...]]] | None:
    """{stage: (text, files read)} as composed before, if every file read still holds what it held; else None."""
    try:
        key = _key(files, shader_dir, defines)
        entry = json.loads(read_regular(_entry(key, folder()), MAX_ENTRY_BYTES, "a cache entry"))
        if entry["key"] != key or set(entry["stages"]) != set(files):
            return None
        sources = entry["sources"]
        for name, text in sources.items():
            if read_regular(Path(name), limit, "a shader file").decode("utf-8") != text:
                return None
        out = {}
        for stage, (text, read) in entry["stages"].items():
            first = str((Path(shader_dir) / files[stage]).resolve())
            if not isinstance(text, str) or not read or read[0] != first \
                    or not all(isinstance(p, str) and p in sources for p in read):
                return None
            out[stage] = (text, tuple(Path(p) for p in read))
        return out
    except (OSError, ValueError, KeyError, TypeError, AttributeError, RuntimeError, UnusableFile):
        return None  # RuntimeError: no home folder to find (Path.home), or an entry nested too deep to decode


def store(files: dict[str, str], shader_dir: Path, defines: dict[str, int | bool],
          stages: dict[str, tuple[str, tuple[Path, ...]]], read: dict[str, dict[Path, str]]) -> None:
    """Keep what composition made, with `read` (each stage's files, with their text as it read them), if the stages
    read the same text of every file they share (none was saved in between), every file lies directly in
    `shader_dir` and the folder holds no symlink (an entry names the files a link led to, and a link can be
    pointed elsewhere); then the least recently made entries beyond MAX_ENTRIES go."""
    texts: dict[Path, str] = {}
    for stage_texts in read.values():
        for path, text in stage_texts.items():
            if texts.setdefault(path, text) != text:
                return
    root = Path(shader_dir).resolve()
    used = {path for _, paths in stages.values() for path in paths}
    if any(path.parent != root or path not in texts for path in used):
        return
    try:
        if any(path.is_symlink() for path in Path(shader_dir).iterdir()):
            return
        where = folder()
        key = _key(files, shader_dir, defines)
        entry = {"key": key, "sources": {str(path): texts[path] for path in sorted(used)},
                 "stages": {stage: [text, [str(p) for p in paths]] for stage, (text, paths) in stages.items()}}
        payload = json.dumps(entry).encode()
        atomic_write(_entry(key, where), lambda out: out.write(payload), cache=True)
        kept = sorted(where.glob("*.json"), key=lambda p: p.stat().st_mtime_ns)
        for old in kept[:-MAX_ENTRIES]:
            old.unlink(missing_ok=True)
    except (OSError, ValueError, RuntimeError, LabError):
        return
