"""Named arrays in one file, as the grader's cache and its child's answers keep them: a .npy record of the names,
then one .npy record per array. np.savez's zip costs a CRC-32 and a copy of every byte each way (a 320x240
reference: 8 ms to write and 8 ms to read, against 5 ms and 2 ms); nothing here is pickled. A file cut short
fails to read (ValueError or EOFError), as a damaged zip does."""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import numpy as np

SUFFIX = ".arrays"


def write_arrays(fh: BinaryIO, **arrays: np.ndarray) -> None:
    np.save(fh, np.array(list(arrays), dtype=str), allow_pickle=False)
    for a in arrays.values():
        np.save(fh, np.asarray(a), allow_pickle=False)


def read_arrays(path: Path) -> dict[str, np.ndarray]:
    """The arrays `write_arrays` wrote to `path`, by name."""
    with open(path, "rb") as fh:
        names = np.load(fh, allow_pickle=False)
        if names.ndim != 1 or names.dtype.kind != "U":
            raise ValueError(f"{path}: no array names at the start")
        out = {str(n): np.load(fh, allow_pickle=False) for n in names}
        if fh.read(1):
            raise ValueError(f"{path}: bytes after the last array")
    return out
