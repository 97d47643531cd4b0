"""A graded submission: the table a terminal prints, the JSON report, Gradescope's results.json, a CSV row, the
sheets of failed checks and a notebook's HTML."""

from __future__ import annotations

import base64
import html
import json
from dataclasses import dataclass
from pathlib import Path

from .results import CheckResult
from .model import Exercise

GRADESCOPE_HIDDEN = "after_published"
"""Gradescope's visibility for tests of hidden scenes: shown once the grades are published."""


def _points(x: float) -> str:
    return f"{x:g}"


@dataclass
class Report:
    exercise: Exercise
    submission: str
    checks: list[CheckResult]
    renderer: str

    @property
    def score(self) -> float:
        return float(sum(c.points for c in self.checks))

    @property
    def max_score(self) -> float:
        return float(sum(c.max_points for c in self.checks))

    @property
    def passed(self) -> bool:
        return all(c.status == "pass" for c in self.checks)

    @property
    def mistakes(self) -> list[str]:
        """The catalogue ids named by any check, in order of first appearance."""
        out: list[str] = []
        for c in self.checks:
            for m in (c.diagnosis.mistakes if c.diagnosis else []):
                if m not in out:
                    out.append(m)
        return out

    def hints(self) -> dict[str, str]:
        out = {}
        for c in self.checks:
            if c.diagnosis:
                out.update(zip(c.diagnosis.mistakes, c.diagnosis.hints))
        return out

    def to_dict(self) -> dict:
        return {"exercise": self.exercise.name, "title": self.exercise.title, "submission": self.submission,
                "score": self.score, "max_score": self.max_score, "renderer": self.renderer,
                "mistakes": self.mistakes, "hints": self.hints(), "checks": [c.to_dict() for c in self.checks]}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False) + "\n"

    def text(self) -> str:
        """The terminal report: one line per check, its diagnosis under it, the hints at the end."""
        lines = [f"{self.exercise.title} ({self.exercise.name}): {self.submission}"]
        width = max((len(c.label) + 9 * c.hidden for c in self.checks), default=0)
        for c in self.checks:
            label = c.label + (" (hidden)" if c.hidden else "")
            lines.append(f"  {c.status.upper() if c.status != 'pass' else 'pass':<13} "
                         f"{_points(c.points):>4}/{_points(c.max_points):<4} {label:<{width}}")
            if c.diagnosis is not None:
                lines.append(f"      {c.diagnosis.message}")
            elif c.status != "pass":
                for d in c.details[:1]:
                    lines += ["      " + l for l in d.splitlines()[:12]]
        lines.append(f"score {_points(self.score)}/{_points(self.max_score)}")
        for mid, hint in self.hints().items():
            lines.append(f"hint ({mid}): {' '.join(hint.split())}")
        return "\n".join(lines) + "\n"

    def gradescope(self) -> dict:
        """Gradescope's results.json: score, tests[] (name, score, max_score, output, visibility), output."""
        tests = []
        for c in self.checks:
            output = c.status if c.status != "fail" else "fail: " + (c.diagnosis.message if c.diagnosis else "")
            if c.status not in ("pass", "fail") and c.details:
                output += "\n" + c.details[0]
            if c.diagnosis and c.diagnosis.hints:
                output += "\n\n" + "\n\n".join(c.diagnosis.hints)
            tests.append({"name": c.label, "score": c.points, "max_score": c.max_points, "output": output,
                          "visibility": GRADESCOPE_HIDDEN if c.hidden else "visible"})
        return {"score": self.score, "output": f"{self.exercise.title}: {_points(self.score)}/"
                f"{_points(self.max_score)} points", "tests": tests, "visibility": "visible",
                "stdout_visibility": "hidden"}

    def csv_row(self) -> dict[str, str]:
        status = "ok" if all(c.status in ("pass", "fail") for c in self.checks) else \
            next(c.status for c in self.checks if c.status not in ("pass", "fail"))
        row = {"submission": self.submission, "score": _points(self.score), "max_score": _points(self.max_score),
               "status": status, "mistakes": " ".join(self.mistakes)}
        row.update({c.label: _points(c.points) for c in self.checks})
        return row

    def write_sheets(self, folder: Path) -> list[Path]:
        """One PNG per failed check (student | expected | signed difference), atomically; returns the paths."""
        from ..atomic_io import output_folder
        from ..image import save_png
        from .sheet import sheet_image

        out = []
        for i, c in enumerate(self.checks):
            if c.sheet is None:
                continue
            output_folder(folder)
            name = f"{i + 1:02d}-{_slug(c.label)}.png"
            out.append(save_png(folder / name, sheet_image(c)))
        return out

    def _repr_html_(self) -> str:
        rows = []
        for c in self.checks:
            why = c.diagnosis.message if c.diagnosis else (c.details[0].splitlines()[0] if c.details else "")
            colour = "#2a7" if c.status == "pass" else "#c33"
            rows.append(f"<tr><td>{html.escape(c.label)}{' (hidden)' if c.hidden else ''}</td>"
                        f"<td style='color:{colour}'>{html.escape(c.status)}</td>"
                        f"<td>{_points(c.points)}/{_points(c.max_points)}</td><td>{html.escape(why)}</td></tr>")
        parts = [f"<h4>{html.escape(self.exercise.title)}: {_points(self.score)}/{_points(self.max_score)}</h4>",
                 "<table><tr><th>check</th><th>status</th><th>points</th><th>diagnosis</th></tr>",
                 *rows, "</table>"]
        first = next((c for c in self.checks if c.sheet is not None), None)
        if first is not None:
            from ..image import png_bytes
            from .sheet import sheet_image

            data = base64.b64encode(png_bytes(sheet_image(first))).decode()
            parts.append(f"<p>{html.escape(first.label)}:</p><img src='data:image/png;base64,{data}'/>")
        for mid, hint in self.hints().items():
            parts.append(f"<p><b>{html.escape(mid)}</b>: {html.escape(' '.join(hint.split()))}</p>")
        return "\n".join(parts)

    def __repr__(self) -> str:
        return self.text()


def _slug(text: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in text.lower()).strip("-")[:60] or "check"
