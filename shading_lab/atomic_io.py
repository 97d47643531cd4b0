"""Atomic writes: every output is written to a temporary file beside its target, flushed, and renamed into place,
so a failure or Ctrl-C never leaves a partial file and never destroys the previous one. Screenshots use
`atomic_write_new`, which never replaces an existing file. Also the checks of output names and folders made
before any work starts (`output_target`, `output_folder`, `refuse_inputs`).
"""

from __future__ import annotations

import errno
import io
import os
import stat
from pathlib import Path
from typing import Callable, Iterable

from .errors import LabError
from .safe_files import KINDS as _KINDS


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


NAME_MAX = 255
"""The longest file name (in bytes) the common Linux file systems allow."""
_TMP_EXTRA = len(".") + len(".") + 8 + len(".tmp")
"""What the temporary name adds around the target's name: '.NAME.' + 8 random characters + '.tmp'."""


def _temporary_prefix(name: str) -> str:
    """'.NAME.', shortened at a character boundary so that the temporary name still fits NAME_MAX bytes:
    every name the file system accepts as an output stays usable."""
    return "." + os.fsencode(name)[:NAME_MAX - _TMP_EXTRA].decode("utf-8", "ignore") + "."


def _create_temporary(folder: Path, name: str) -> tuple[int, str]:
    """A new, empty file '.NAME.XXXXXXXX.tmp' in `folder`, opened as `tempfile.mkstemp` opens one (created only if
    absent, mode 0600, a symlink not followed, closed in child processes): without `tempfile`, whose imports
    (`shutil` with its compression modules, `random`) cost a cold render 3-4 ms."""
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    prefix = _temporary_prefix(name)
    for _ in range(100):
        tmp = os.path.join(folder, f"{prefix}{os.urandom(4).hex()}.tmp")
        try:
            return os.open(tmp, flags, 0o600), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no unused temporary name was found", str(folder))


def output_target(path: str | Path) -> Path:
    """The file an output name really writes: a symlink is written through (the link stays, its target gets
    the new content); a device, FIFO or socket is refused rather than replaced by a regular file."""
    path = Path(path)
    try:
        if path.is_symlink():
            path = Path(os.path.realpath(path))
        info = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        return path
    except OSError as exc:
        raise LabError(f"{path}: cannot be used as an output ({exc.strerror or exc}). Nothing was written.") from None
    if stat.S_ISDIR(info.st_mode):
        raise LabError(f"{path}: is a folder; an output file name was expected. Nothing was written.")
    kind = _KINDS.get(stat.S_IFMT(info.st_mode))
    if kind is not None:
        raise LabError(f"{path}: is {kind}, not a regular file; an output file name (a new or a regular file) was "
                       "expected, and the lab never replaces special files. Nothing was written.")
    return path


def refuse_inputs(output: str | Path, inputs: Iterable[str | Path], what: str = "the output") -> None:
    """Refuse an output that is one of the files a command reads (the scene, its meshes, the shaders)."""
    target = Path(output)
    if not target.exists():
        return
    for source in inputs:
        try:
            same = os.path.samefile(target, source)
        except OSError:
            continue
        if same:
            raise LabError(f"{output}: is {what}, but it is also an input of this command ({source}); writing it "
                           "would destroy the input. A different output name was expected. Nothing was written.")


def _keep_owner_and_mode(tmp: str, previous: os.stat_result | None) -> None:
    """A replaced file keeps its permission bits and, where the caller may set them, its owner and group;
    a new file gets the umask's permissions."""
    if previous is None:
        os.chmod(tmp, 0o666 & ~_umask())
        return
    if (previous.st_uid, previous.st_gid) != (os.geteuid(), os.getegid()):
        try:
            os.chown(tmp, previous.st_uid, previous.st_gid)
        except PermissionError:
            pass
    os.chmod(tmp, stat.S_IMODE(previous.st_mode))


def _write_temporary(path: Path, write: Callable[[io.BufferedWriter], None],
                     previous: os.stat_result | None = None, durable: bool = True) -> str:
    """Write the whole content to a new temporary file beside `path`, flushed (to disk if `durable`); return its
    name."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = _create_temporary(path.parent, path.name)
    except OSError as exc:
        raise LabError(f"{path}: cannot write here ({exc.strerror or exc}); a writable folder was expected. "
                       "Nothing was written.") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        _keep_owner_and_mode(tmp, previous)
    except BaseException as exc:
        _discard(tmp)
        if isinstance(exc, OSError):
            raise LabError(f"{path}: writing failed ({exc.strerror or exc}); the previous file, if any, is "
                           "unchanged.") from None
        raise
    return tmp


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _sync_folder(folder: Path) -> None:
    """Make the rename itself durable (best effort: not every file system lets a folder be fsynced)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: str | Path, write: Callable[[io.BufferedWriter], None], cache: bool = False) -> Path:
    """Call `write(file)` on a temporary file in the target's folder, then rename it over the target.

    Until the rename the target is untouched, so a failure, Ctrl-C, SIGTERM or SIGHUP (the CLI turns
    both into an exception) at any point leaves either the previous file or the complete new one, and
    never a temporary file. A replaced file keeps its mode and owner; a symlink is written through; a
    special file is refused (`output_target`). OSErrors become a LabError. Returns the name as given.

    `cache`: a file the lab can make again (`glsl_cache`): whatever is at the name is replaced, a symlink
    included (never written through), with the umask's permissions, and nothing is synced to disk.
    """
    given = Path(path)
    target = given if cache else output_target(given)
    try:
        previous = None if cache else target.stat()
    except OSError:
        previous = None
    tmp = _write_temporary(target, write, previous, durable=not cache)
    try:
        os.replace(tmp, target)
    except BaseException as exc:
        _discard(tmp)
        if isinstance(exc, OSError):
            raise LabError(f"{given}: cannot be replaced ({exc.strerror or exc}); the previous file, if any, is "
                           "unchanged.") from None
        raise
    if not cache:
        _sync_folder(target.parent)
    return given


def output_folder(path: str | Path, create: bool = True) -> Path:
    """A folder for a command's several outputs (compare, studies), made if missing; a file in its place, a
    parent that is a file, or a folder that cannot be written is a LabError before any work starts.

    With create=False nothing is made: the folder, or the nearest folder above it that exists, is checked
    instead, and the first write makes the rest (`atomic_write` makes missing parents), so a command refused
    later leaves no empty folder behind."""
    path = Path(path)
    if not create:
        existing = path
        while not existing.exists() and existing != existing.parent:
            if existing.is_symlink():
                break
            existing = existing.parent
        made = "cannot be made as the output folder ({}); a folder that can be created and written was expected."
        if existing.exists() and not existing.is_dir():
            if existing == path:
                raise LabError(f"{path}: exists and is not a folder; a folder for the outputs was expected.")
            raise LabError(f"{path}: " + made.format(os.strerror(errno.ENOTDIR)))
        if existing.exists() and not os.access(existing, os.W_OK | os.X_OK):
            if existing == path:
                raise LabError(f"{path}: the output folder cannot be written (permission denied); a writable "
                               "folder was expected.")
            raise LabError(f"{path}: " + made.format(os.strerror(errno.EACCES)))
        return path
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise LabError(f"{path}: exists and is not a folder; a folder for the outputs was expected.") from None
    except OSError as exc:
        raise LabError(f"{path}: cannot be made as the output folder ({exc.strerror or exc}); a folder that can be "
                       "created and written was expected.") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise LabError(f"{path}: the output folder cannot be written (permission denied); a writable folder was "
                       "expected.")
    return path


def atomic_write_new(path: str | Path, write: Callable[[io.BufferedWriter], None], limit: int = 10000) -> Path:
    """Like `atomic_write`, but never replaces a file: `shot.png` becomes `shot-2.png`, `shot-3.png`, ...

    The complete temporary file is hard-linked to the first free name (link fails if the name exists,
    so two writers cannot take the same one), then the temporary name is removed. For screenshots.
    """
    path = Path(path)
    tmp = _write_temporary(path, write)
    try:
        for n in range(1, limit + 1):
            candidate = path if n == 1 else path.with_name(f"{path.stem}-{n}{path.suffix}")
            try:
                os.link(tmp, candidate)
            except FileExistsError:
                continue
            except OSError as exc:
                raise LabError(f"{candidate}: cannot be written ({exc.strerror or exc}). Nothing was "
                               "overwritten.") from None
            _sync_folder(path.parent)
            return candidate
        raise LabError(f"{path}: {limit} files of this name already exist; none was overwritten.")
    finally:
        _discard(tmp)


def save_text(path: str | Path, text: str) -> Path:
    """UTF-8 text (CSV, reports), written atomically."""
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))
