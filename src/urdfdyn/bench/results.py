"""What a benchmark run measured.

:class:`Timing`, :class:`Fit`, :class:`Target`, :class:`Memory` and the whole
:class:`BenchResult`, which renders itself (text, Markdown, JSON, a plot).
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field

import numpy as np

from .._util.jsonio import dumps
from . import format as _format
from .spec import MEMORY_BOUND_BYTES, MODES, QUANTITIES, SCHEMA, SWEEP_ENGINES

__all__ = ["BenchResult", "Timing", "Fit", "Target", "Memory", "fits_of"]


@dataclass
class Timing:
    """Per-state time of one engine, quantity and mode at one n [s].

    ``mode`` is ``"batch"`` (one call on ``batch`` states, divided by ``batch``) or ``"single"``
    (one call per state, ``calls`` of them, divided by ``calls``). ``path`` names the code path
    timed (for Pinocchio: which of its batch/loop paths was fastest).
    """

    engine: str
    quantity: str
    mode: str
    n: int
    per_state_s: float
    p25_s: float
    p75_s: float
    min_s: float
    max_s: float
    repeats: int
    states: int
    path: str = ""

    @property
    def spread(self) -> float:
        """Half the interquartile range relative to the median."""
        return 0.5 * (self.p75_s - self.p25_s) / self.per_state_s if self.per_state_s else 0.0


@dataclass
class Fit:
    """Log-log slope of per-state time vs n: time ∝ n^exponent over ``n_min`` … ``n_max``.

    ``span`` is ``"all"`` (every n of the sweep) or ``"large"`` (the larger half of the n, at
    least 3 points: closer to the asymptotic exponent, less call overhead in it).
    """

    engine: str
    quantity: str
    mode: str
    exponent: float
    n_min: int
    n_max: int
    span: str = "all"


@dataclass
class Target:
    """A speed target: a ratio and whether it meets its limit.

    ``ratio`` is engine / reference, or seconds for wall-clock targets; ``limit`` ``None`` means
    reported only.
    """

    name: str
    ratio: float
    limit: float | None
    detail: str

    @property
    def met(self) -> bool | None:
        """Whether ``ratio <= limit``; ``None`` when there is no limit."""
        return None if self.limit is None else bool(self.ratio <= self.limit)


@dataclass
class Memory:
    """Peak memory traced (tracemalloc) during one batched call [bytes], and its output's size."""

    engine: str
    quantity: str
    n: int
    states: int
    peak_bytes: int
    output_bytes: int

    @property
    def within_bound(self) -> bool:
        """``peak − output <= MEMORY_BOUND_BYTES``."""
        return self.peak_bytes - self.output_bytes <= MEMORY_BOUND_BYTES


@dataclass
class BenchResult:
    """Everything one benchmark run measured; see :func:`run_bench`."""

    machine: dict
    config: dict
    timings: list[Timing] = field(default_factory=list)
    fits: list[Fit] = field(default_factory=list)
    targets: list[Target] = field(default_factory=list)
    memory: list[Memory] = field(default_factory=list)

    def timing(self, engine: str, quantity: str, mode: str, n: int) -> Timing | None:
        """The timing of ``(engine, quantity, mode, n)``, or ``None`` if it was not measured."""
        return next((t for t in self.timings if (t.engine, t.quantity, t.mode, t.n)
                     == (engine, quantity, mode, n)), None)

    def to_dict(self) -> dict:
        """Plain data with stable keys (``schema`` names the layout)."""
        return {"schema": SCHEMA, "machine": self.machine, "config": self.config,
                "timings": [asdict(t) for t in self.timings],
                "fits": [asdict(f) for f in self.fits],
                "targets": [{**asdict(t), "met": t.met} for t in self.targets],
                "memory": [{**asdict(m), "within_bound": m.within_bound} for m in self.memory],
                "memory_bound_bytes": MEMORY_BOUND_BYTES}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text (non-finite numbers as ``"nan"``/``"inf"`` strings)."""
        return dumps(self.to_dict(), indent=2)

    def to_text(self) -> str:
        """Plain-text report: header lines, then one aligned table per section."""
        return _format.to_text(self)

    def to_markdown(self) -> str:
        """Markdown report: the same tables as pipe tables."""
        return _format.to_markdown(self)

    def plot(self, path: str | os.PathLike) -> None:
        """Write a log-log plot of per-state cost vs n (one line per engine and quantity)."""
        _format.plot(self, path)

def fits_of(timings: list[Timing]) -> list[Fit]:
    """Least-squares slope of log(time) vs log(n) per engine, quantity and mode.

    Fitted over all n and over the larger half of them.
    """
    dofs = sorted({t.n for t in timings})
    large = [n for n in dofs if n >= dofs[len(dofs) // 2]]
    spans = [("all", dofs)] + ([("large", large)] if 3 <= len(large) < len(dofs) else [])
    fits = []
    for engine in SWEEP_ENGINES:
        for quantity in QUANTITIES:
            for mode in MODES:
                for span, ns in spans:
                    pts = sorted((t.n, t.per_state_s) for t in timings
                                 if (t.engine, t.quantity, t.mode) == (engine, quantity, mode)
                                 and t.n in ns)
                    if len(pts) < 2:
                        continue
                    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
                    fits.append(Fit(engine, quantity, mode, float(np.polyfit(x, y, 1)[0]),
                                    pts[0][0], pts[-1][0], span))
    return fits
