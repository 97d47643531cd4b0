"""Reading the files a user names — scenes, meshes, the files a mesh pulls in — without hanging or running away.

A FIFO given as a scene blocks forever on open and on read; `/dev/zero` reads until memory runs out; a
folder, a socket or a symlink loop fails with errors that do not say what went wrong. Every input file is
therefore stat'ed first (following links), refused unless it is a regular file, opened without blocking,
checked again on the open descriptor (it may have been swapped in between), and read only up to a size cap
that the caller states (`read_regular`). The messages (`UnusableFile.reason`) say what the file is instead.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

KINDS = {stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device", stat.S_IFIFO: "a FIFO (named pipe)",
         stat.S_IFSOCK: "a socket"}
"""What a special file is called in messages (the output checks in image.py use the same words)."""

_READ_CHUNK = 1 << 20


class UnusableFile(Exception):
    """A file that must not be read as asked; `reason` completes "PATH: ..." ("is a FIFO (named pipe), ...").

    `kind` is "missing" (no such file), "unreadable" (the system refused to read it) or "refused" (the lab
    does not read it: a special file, a folder, a loop, too large).
    """

    def __init__(self, path: Path, reason: str, kind: str = "refused"):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason, self.kind = path, reason, kind


def describe_size(size: int) -> str:
    """A byte count as a person reads it: '7.6 GB', '1 MiB' for round binary sizes, '512 bytes'."""
    for unit, scale in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if size >= scale and size % scale == 0:
            return f"{size // scale} {unit}"
    for unit, scale in (("GB", 10**9), ("MB", 10**6), ("KB", 10**3)):
        if size >= scale:
            return f"{size / scale:.1f} {unit}"
    return f"{size} bytes"


def _too_large(path: Path, size: str, limit: int, what: str) -> UnusableFile:
    return UnusableFile(path, f"is {size}, more than the {describe_size(limit)} {what} may have")


def _oserror(path: Path, exc: OSError) -> UnusableFile:
    if exc.errno in (errno.ENOENT, errno.ENOTDIR):
        return UnusableFile(path, "does not exist", "missing")
    if exc.errno == errno.ELOOP:
        return UnusableFile(path, "is a symbolic link that loops (or a chain of more than 40 links)")
    if exc.errno == errno.ENAMETOOLONG:
        return UnusableFile(path, "is a name longer than the file system allows")
    return UnusableFile(path, f"cannot be read ({exc.strerror or exc})", "unreadable")


def check_regular(path: Path, limit: int, what: str) -> os.stat_result:
    """The status of `path` (links followed) if it is a regular file of at most `limit` bytes; else UnusableFile.

    `what` names the file in the size message ("a scene file", "a mesh file").
    """
    try:
        info = os.stat(path)
    except OSError as exc:
        raise _oserror(path, exc) from None
    except ValueError as exc:  # a NUL byte in the name
        raise UnusableFile(path, f"is not a usable file name ({exc})") from None
    if stat.S_ISDIR(info.st_mode):
        raise UnusableFile(path, "is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise UnusableFile(path, f"is {KINDS.get(stat.S_IFMT(info.st_mode), 'a special file')}, not a regular file")
    if info.st_size > limit:
        raise _too_large(path, f"{info.st_size:,} bytes", limit, what)
    return info


def _open_checked(path: Path, limit: int, what: str) -> tuple[int, int]:
    """A descriptor for reading `path`, opened without blocking and checked to be the regular file stat'ed,
    and the file's size."""
    before = check_regular(path, limit, what)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as exc:
        raise _oserror(path, exc) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or (info.st_dev, info.st_ino) != (before.st_dev, before.st_ino):
        os.close(fd)
        raise UnusableFile(path, "was replaced by another file while it was opened; a regular file was expected")
    return fd, info.st_size


def read_regular(path: str | Path, limit: int, what: str) -> bytes:
    """The whole content of the regular file `path`, read without blocking and never more than `limit` bytes.

    A file that grows past the limit while it is read (or reports a size of 0, as files in /proc do) is
    refused as soon as the limit is passed, so memory never grows beyond it.
    """
    path = Path(path)
    fd, size = _open_checked(path, limit, what)
    chunks, total = [], 0
    try:
        while True:
            try:  # the stated size in one read (one copy in memory), then chunks if the file says less
                chunk = os.read(fd, min(limit + 1 - total, max(size + 1 - total, _READ_CHUNK)))
            except OSError as exc:
                raise _oserror(path, exc) from None
            if not chunk:
                return b"".join(chunks)
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise _too_large(path, "larger than that (it grew while it was read)", limit, what)
    finally:
        os.close(fd)


def probe_regular(path: str | Path, limit: int, what: str) -> bool:
    """Check that `path` is a regular file of at most `limit` bytes that can be read; True if it is empty."""
    path = Path(path)
    fd, _ = _open_checked(path, limit, what)
    try:
        return os.read(fd, 1) == b""
    except OSError as exc:
        raise _oserror(path, exc) from None
    finally:
        os.close(fd)
