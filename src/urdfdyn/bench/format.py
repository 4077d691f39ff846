"""Rendering of a bench result (:class:`~urdfdyn.bench.results.BenchResult`): tables, the plot.

Both table formats come from one list of ``(title, headers, rows)`` built by :func:`tables`.
"""

from __future__ import annotations

import os

from .._util.tables import markdown_table, text_table
from .spec import FULL_BATCH_DOF, MEMORY_BOUND_BYTES, MODES, QUANTITIES, SWEEP_ENGINES

__all__ = ["tables", "to_text", "to_markdown", "plot"]

_ENGINE_SHORT = {"lagrangian": "lag", "lagrangian-textbook": "lag-tb", "newton-euler": "ne",
                 "pinocchio": "pin"}


def _us(seconds: float) -> str:
    """A per-state time [s] in µs with 3 significant digits."""
    us = seconds * 1e6
    return f"{us:.3g}" if us < 1000 else f"{us:.0f}"


def _header(result) -> list[str]:
    m, c = result.machine, result.config
    return [f"machine: {m.get('cpu')}, {m.get('cores')} cores; python {m.get('python')}, "
            f"numpy {m.get('numpy')}, pinocchio {m.get('pinocchio')}, urdfdyn {m.get('urdfdyn')}",
            f"per-state time [µs]: median of {c['repeats']} timed repeats after a warm-up, "
            f"± half the interquartile range; batch = one call on {c['batch']} states "
            f"(n ≤ {FULL_BATCH_DOF}; {c['batch']}·({FULL_BATCH_DOF}/n)² beyond), single = "
            f"{c['single_calls']} calls of one state; one thread. Absolute times vary with the "
            f"machine and its load: read the ratios."]


def tables(result) -> list[tuple[str, list[str], list[list[str]]]]:
    """The result as tables: ``[(title, headers, rows), ...]``."""
    out = []
    dofs = sorted({t.n for t in result.timings})
    present = {t.engine for t in result.timings}
    engines = [e for e in SWEEP_ENGINES if e in present]
    for mode in MODES:
        rows = []
        for quantity in QUANTITIES:
            for n in dofs:
                cells = {e: result.timing(e, quantity, mode, n) for e in engines}
                if not any(cells.values()):
                    continue
                pin = cells["pinocchio"]
                row = [quantity, str(n)]
                row += [f"{_us(t.per_state_s)} ±{100 * t.spread:.0f}%" if t else "–"
                        for t in cells.values()]
                row += [f"{cells[e].per_state_s / pin.per_state_s:.2f}"
                        if cells[e] and pin else "–" for e in engines if e != "pinocchio"]
                rows.append(row)
        title = ("per state in a batch" if mode == "batch" else "single-state calls")
        out.append((f"Per-state time [µs], {title}",
                    ["quantity", "n", *engines,
                     *(f"{_ENGINE_SHORT[e]}/pin" for e in engines if e != "pinocchio")], rows))
    if result.fits:
        spans = {f.span: (f.n_min, f.n_max) for f in result.fits}
        headers = ["quantity", "mode"]
        for e in engines:
            headers += [f"{_ENGINE_SHORT[e]} n={lo}…{hi}" for lo, hi in spans.values()]
        rows = []
        for quantity in QUANTITIES:
            for mode in MODES:
                fits = {(f.engine, f.span): f for f in result.fits
                        if (f.quantity, f.mode) == (quantity, mode)}
                if fits:
                    rows.append([quantity, mode] + [
                        f"{fits[e, span].exponent:.2f}" if (e, span) in fits else "–"
                        for e in engines for span in spans])
        out.append(("Growth exponent: log-log slope of per-state time vs n, over all n and over "
                    "the larger n (lag = lagrangian, lag-tb = textbook M·q̈ + C·q̇ + g, "
                    "ne = newton-euler, pin = pinocchio)",
                    headers, rows))
    if result.targets:
        rows = [[t.name, f"{t.ratio:.3g}", "–" if t.limit is None else f"≤ {t.limit:g}",
                 {True: "met", False: "NOT MET", None: "(report)"}[t.met], t.detail]
                for t in result.targets]
        out.append((f"Speed targets at planar_6dof, batch {result.config['batch']}, measured "
                    "side by side", ["target", "ratio", "limit", "status", "measured"], rows))
    if result.memory:
        m0 = result.memory[0]
        rows = [[m.engine, m.quantity, f"{m.peak_bytes / 2**20:.1f}",
                 f"{m.output_bytes / 2**20:.1f}",
                 f"{(m.peak_bytes - m.output_bytes) / 2**20:.1f}",
                 "yes" if m.within_bound else "NO"] for m in result.memory]
        out.append((f"Peak memory of one batched call (tracemalloc), n = {m0.n}, "
                    f"{m0.states} states [MiB]; bound: peak − output ≤ "
                    f"{MEMORY_BOUND_BYTES / 2**20:g} MiB",
                    ["engine", "quantity", "peak", "output", "peak − output", "within bound"],
                    rows))
    return out


def to_text(result) -> str:
    """Plain-text report: header lines, then one aligned table per section."""
    lines = ["urdfdyn bench: Lagrangian vs Newton–Euler vs Pinocchio", *_header(result)]
    for title, headers, rows in tables(result):
        lines += ["", title, *text_table(headers, rows)]
    return "\n".join(lines)


def to_markdown(result) -> str:
    """Markdown report: the same tables as pipe tables."""
    lines = [f"- {x}" for x in _header(result)]
    for title, headers, rows in tables(result):
        lines += ["", f"**{title}**", "", *markdown_table(headers, rows)]
    return "\n".join(lines)


def plot(result, path: str | os.PathLike) -> None:
    """Log-log per-state cost vs n: one panel per quantity, one line per engine and mode."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    from .._util.files import atomic_open

    colors = {"lagrangian": "tab:red", "lagrangian-textbook": "tab:orange",
              "newton-euler": "tab:blue", "pinocchio": "tab:gray"}
    dofs = sorted({t.n for t in result.timings})
    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(13, 4.8), sharey=True)
    handles = {}
    for ax, quantity in zip(axes, QUANTITIES, strict=True):
        for engine in SWEEP_ENGINES:
            for mode, style in (("batch", "-o"), ("single", "--s")):
                pts = sorted((t.n, t.per_state_s * 1e6) for t in result.timings
                             if (t.engine, t.quantity, t.mode) == (engine, quantity, mode))
                if pts:
                    (line,) = ax.plot(*zip(*pts, strict=True), style, color=colors[engine],
                                      markersize=3.5,
                                      linewidth=1.4 if mode == "batch" else 1.0)
                    handles[f"{engine}, {mode}"] = line
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(dofs)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_title(quantity)
        ax.set_xlabel("DOF n")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("time per state [µs]")
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=8,
               frameon=False)
    m = result.machine
    fig.suptitle(f"urdfdyn bench: per-state cost vs DOF (batch: {result.config['batch']} states "
                 f"per call; single: one per call). {m.get('cpu')}, {m.get('cores')} cores: "
                 "absolute times vary, read the ratios", fontsize=9)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=110)
    plt.close(fig)
