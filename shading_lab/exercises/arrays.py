"""Named arrays in one file, as the grader's cache and its child's answers keep them: a .npy record of the names,
one of their CRC-32s, then one .npy record per array. np.savez's zip costs a copy of every byte each way (a
320x240 reference: 8 ms to write and 8 ms to read, against about 5 and 4 here, the CRC-32s 1 ms of that); nothing
here is pickled. A file cut short or with bytes after its last array fails to read (ValueError or EOFError), and
so does one whose data does not match its CRC-32 (a damaged sector of the right length), as a damaged zip does."""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..atomic_io import atomic_write

SUFFIX = ".arrays"


def _crc(a: np.ndarray) -> int:
    return zlib.crc32(np.ascontiguousarray(a).view(np.uint8).reshape(-1)) if a.size else 0


def write_arrays(fh: BinaryIO, **arrays: np.ndarray) -> None:
    """Write `arrays` to `fh` by name (dtype, shape and bits kept), each with its CRC-32, for `read_arrays`."""
    values = [np.asarray(a) for a in arrays.values()]
    np.save(fh, np.array(list(arrays), dtype=str), allow_pickle=False)
    np.save(fh, np.array([_crc(a) for a in values], dtype=np.uint32), allow_pickle=False)
    for a in values:
        np.save(fh, a, allow_pickle=False)


def save_arrays(path: Path, **arrays: np.ndarray) -> None:
    """`write_arrays` into `path` whole or not at all (`atomic_write` as for a cache: not fsynced, since the cache
    and the child's answers can be computed again). Raises LabError; nothing is left behind."""
    atomic_write(path, lambda fh: write_arrays(fh, **arrays), cache=True)


def read_arrays(path: Path) -> dict[str, np.ndarray]:
    """The arrays `write_arrays` wrote to `path`, by name; ValueError where a CRC-32 does not match."""
    with open(path, "rb") as fh:
        names = np.load(fh, allow_pickle=False)
        if names.ndim != 1 or names.dtype.kind != "U":
            raise ValueError(f"{path}: no array names at the start")
        crcs = np.load(fh, allow_pickle=False)
        if crcs.shape != names.shape or crcs.dtype != np.uint32:
            raise ValueError(f"{path}: no CRC-32 for each array")
        out = {}
        for name, crc in zip(names, crcs):
            a = np.load(fh, allow_pickle=False)
            if _crc(a) != int(crc):
                raise ValueError(f"{path}: array {str(name)!r} does not match its CRC-32")
            out[str(name)] = a
        if fh.read(1):
            raise ValueError(f"{path}: bytes after the last array")
    return out
