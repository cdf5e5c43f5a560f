"""The report being written: text, figures and the claims table."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from suspension_ctrl.engine import closed_form, stepping


@dataclass
class Claim:
    """A statement of the reference study beside this project's measurement."""

    section: str
    claim: str
    reference: str
    exact: str
    verdict: str
    values: dict[str, Any] = field(default_factory=dict)


@dataclass
class Report:
    """Accumulates markdown, figures and claims while the study runs."""

    output: Path
    parts: list[str] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)

    @property
    def figures(self) -> Path:
        """Folder of the PNG figures."""
        return self.output / "figures"

    def add(self, text: str) -> None:
        """Append markdown."""
        self.parts.append(text.strip("\n") + "\n")

    def figure(self, fig: Any, name: str, caption: str) -> None:
        """Save ``fig`` as ``figures/name.png`` and reference it in the markdown."""
        import matplotlib.pyplot as plt

        self.figures.mkdir(parents=True, exist_ok=True)
        fig.savefig(self.figures / f"{name}.png", dpi=120)
        plt.close(fig)
        self.add(f"![{caption}](figures/{name}.png)\n\n*{caption}*\n")

    def claim(self, **kwargs: Any) -> None:
        """Record a claim for the summary table."""
        self.claims.append(Claim(**kwargs))

    def write(self) -> Path:
        """Write ``report.md`` and ``claims.json``; returns the markdown path."""
        self.output.mkdir(parents=True, exist_ok=True)
        path = self.output / "report.md"
        path.write_text("\n".join(self.parts))
        (self.output / "claims.json").write_text(
            json.dumps([c.__dict__ for c in self.claims], indent=2, default=float)
        )
        return path


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported when a figure is drawn)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def peak(q: str, r: float | np.ndarray, zeta: float | np.ndarray) -> np.ndarray:
    """Exact normalised peak of ``q`` at ratio ``r`` and damping ratio ``zeta``."""
    return closed_form.normalised_peaks(r, zeta, [q])[q].peak


def optimal_zeta(q: str, r: float, lo: float = 0.0, hi: float = 1.0) -> tuple[float, float]:
    """Damping ratio minimising the exact peak of ``q`` at ratio ``r`` (grid then refine)."""
    grid = np.linspace(lo, hi, 401)
    vals = peak(q, r, grid)
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(
        lambda z: float(peak(q, r, z)), bounds=(a, b), method="bounded",
        options={"xatol": 1e-10},
    )
    return float(res.x), float(res.fun)


def rk4_peak(q: str, r: float, zeta: float) -> float:
    """Peak of ``q`` by the reference's RK4 at ``tp/10``, read off the samples."""
    return stepping.rk4_thesis(r, zeta).sampled_peaks()[q]
