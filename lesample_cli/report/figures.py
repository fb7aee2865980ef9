"""PNG figures in the style of the paper's Figs. 5-7 and 9, one panel per noise model.

Figs. 5-7 (H in 0.3-0.5): bars of planning and execution time, of mistakes, of actions, with
one standard deviation as error bars. Fig. 9: planning and execution time (and here mistakes) against H.
"""

from __future__ import annotations

import io
from pathlib import Path

from lesample.methods import label
from lesample.report import crossover
from lesample.report.tables import (Row, entropies, noises, ordered_methods, select,
                                    stat)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _png(fig) -> bytes:
    """The figure as PNG bytes: the report writes its files together, atomically."""
    plt = _pyplot()
    blob = io.BytesIO()
    fig.savefig(blob, dpi=110, format="png")
    plt.close(fig)
    return blob.getvalue()


def _bars(data: list[Row], metrics: list[tuple[str, str]], title: str) -> bytes:
    """One row of bar panels per metric (each on its own scale), one column per noise model."""
    plt = _pyplot()
    panels, methods = noises(data), ordered_methods(data)
    fig, axes = plt.subplots(len(metrics), len(panels), figsize=(4.2 * len(panels),
                             3.2 * len(metrics)), squeeze=False)
    for row, (metric, ylabel) in enumerate(metrics):
        for ax, noise in zip(axes[row], panels):
            stats = [stat(select(data, m, noise, low_entropy=True), metric) for m in methods]
            ax.bar(range(len(methods)), [s[0] for s in stats], 0.6,
                   yerr=[s[1] for s in stats], capsize=3, color=f"C{row}")
            ax.set_xticks(range(len(methods)), [label(m) for m in methods],
                          rotation=30, ha="right", fontsize=8)
            ax.set_title(f"noise: {noise}", fontsize=9)
            ax.set_ylabel(ylabel)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _png(fig)


def _sweep(data: list[Row]) -> bytes:
    plt = _pyplot()
    panels = noises(data)
    fig, axes = plt.subplots(3, len(panels), figsize=(4.2 * len(panels), 9.2), squeeze=False)
    hs = entropies(data)
    for col, noise in enumerate(panels):
        for row, (metric, axis_label) in enumerate((("planning_time", "planning time (s)"),
                                               ("execution_time", "execution time (s)"),
                                               ("mistakes", "mistakes"))):
            ax = axes[row][col]
            for method in ordered_methods(data):
                stats = [stat(select(data, method, noise, entropy=h), metric) for h in hs]
                ax.errorbar(hs, [s[0] for s in stats], yerr=[s[1] for s in stats], capsize=2,
                            marker="o", markersize=3, label=label(method))
            ax.set_xlabel("H")
            ax.set_ylabel(axis_label)
            ax.set_title(f"noise: {noise}", fontsize=9)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Planning time, execution time and mistakes against H (cf. Fig. 9)",
                 fontsize=10)
    fig.tight_layout()
    return _png(fig)


def _crossover(found: list) -> bytes:
    """LESAMPLE - FF-Replan against the wrong-top share, one line per noise model, recovery
    and scene size, with 95 % intervals."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(crossover.METRICS),
                             figsize=(4.6 * len(crossover.METRICS), 3.6), squeeze=False)
    lines = sorted({(p.model, p.recovery, p.items) for p in found})
    for ax, metric in zip(axes[0], crossover.METRICS):
        for k, (model, recovery, items) in enumerate(lines):
            pts = [p for p in found if (p.model, p.recovery, p.items) == (model, recovery, items)
                   and p.diffs[metric].n > 1]
            if not pts:
                continue
            ys = [p.diffs[metric].mean for p in pts]
            err = [[p.diffs[metric].mean - p.diffs[metric].low for p in pts],
                   [p.diffs[metric].high - p.diffs[metric].mean for p in pts]]
            ax.errorbar([p.wrong_top for p in pts], ys, yerr=err, capsize=2, marker="o",
                        markersize=3, color=f"C{k}", label=f"{model}, {recovery}, {items} items")
        ax.axhline(0.0, color="black", linewidth=0.7)
        ax.set_xlabel("share of objects whose top class is wrong (--wrong-top)")
        ax.set_ylabel(f"LESAMPLE - FF-Replan: {metric.replace('_', ' ')}")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Where does sampling beat the argmax? Paired differences, 95 % intervals",
                 fontsize=10)
    fig.tight_layout()
    return _png(fig)


def figures(data: list[Row], out: Path) -> dict[Path, bytes]:
    """The figures' files under ``out``, as PNG bytes (written by the caller, together)."""
    pngs = {
        out / "fig5_timing.png": _bars(data, [("planning_time", "planning time (s)"),
                                              ("execution_time", "execution time (s)")],
                                       "Planning and execution time, H in 0.3-0.5 (cf. Fig. 5)"),
        out / "fig6_mistakes.png": _bars(data, [("mistakes", "mistakes per episode")],
                                         "Mistakes, H in 0.3-0.5 (cf. Fig. 6)"),
        out / "fig7_actions.png": _bars(data, [("actions", "actions per episode")],
                                        "Actions, H in 0.3-0.5 (cf. Fig. 7)"),
    }
    if len(entropies(data)) > 1:
        pngs[out / "fig9_entropy_sweep.png"] = _sweep(data)
    found = crossover.points(data)
    if found:
        pngs[out / "crossover.png"] = _crossover(found)
    return pngs
