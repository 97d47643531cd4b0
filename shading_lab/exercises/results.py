"""What grading a check gives: its status, points and diagnosis, and the images a failed check's sheet shows."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

STATUSES = ("pass", "fail", "compile error", "timed out", "refused", "crashed")


@dataclass
class Diagnosis:
    """Why a check failed, in the lecture's terms."""

    terms: list[str]
    region: str | None
    direction: str | None
    mistakes: list[str]
    message: str
    hints: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"terms": self.terms, "region": self.region, "direction": self.direction, "mistakes": self.mistakes,
                "message": self.message, "hints": self.hints}


@dataclass
class SheetData:
    """What a failed check's sheet shows: the 8-bit images, the signed difference and the mistake's region."""

    student: np.ndarray
    expected: np.ndarray
    signed: np.ndarray
    region: np.ndarray


@dataclass
class CheckResult:
    name: str
    mode: str
    scene: str
    hidden: bool
    points: float
    max_points: float
    status: str
    diagnosis: Diagnosis | None = None
    details: list[str] = field(default_factory=list)
    """compare's reasons for a fail, or the compiler log / the reason a render stopped."""
    seconds: float = 0.0
    sheet: SheetData | None = field(default=None, repr=False)

    @property
    def label(self) -> str:
        return f"{self.name} [{self.mode}]"

    def to_dict(self) -> dict:
        return {"name": self.name, "mode": self.mode, "scene": self.scene, "hidden": self.hidden,
                "points": self.points, "max_points": self.max_points, "status": self.status,
                "diagnosis": None if self.diagnosis is None else self.diagnosis.to_dict(), "details": self.details,
                "seconds": round(self.seconds, 4)}
