"""A sweep's plot (sweep.png): each metric against one parameter, a heat map per metric for a
two-parameter grid, else a scatter of each metric against each varying parameter."""

from __future__ import annotations

import json
import math

import numpy as np

#: Metrics plotted by default.
PLOT_METRICS = (
    "shift_duration",
    "inertia_phase_duration",
    "torque_hole_pct",
    "max_abs_jerk",
    "post_lockup_pp_wheel",
    "post_lockup_pp_vehicle",
    "clutch1_friction_energy",
    "clutch2_friction_energy",
)


def varying(rows, columns):
    """The parameter columns that take more than one value among the rows, less those equal to
    an earlier one in every row (the second column of a linked axis a+b)."""
    out = []
    for c in columns:
        values = [json.dumps(r["point"].get(c)) for r in rows]
        if len(set(values)) > 1 and not any(values == [json.dumps(r["point"].get(o)) for r in rows] for o in out):
            out.append(c)
    return out


def _is_grid(rows, var):
    """Two parameters set in every row, every combination once: a full-factorial grid."""
    if len(var) != 2 or any(r["point"].get(v) is None for r in rows for v in var):
        return False
    xs, ys = ({json.dumps(r["point"][v]) for r in rows} for v in var)
    pairs = {(json.dumps(r["point"][var[0]]), json.dumps(r["point"][var[1]])) for r in rows}
    return len(pairs) == len(rows) == len(xs) * len(ys)


def plot(path, rows, columns, metrics=PLOT_METRICS, title=None):
    """One parameter: each metric against it (failed points as red crosses on the axis). Two
    parameters of a full grid: a heat map per metric. Otherwise each metric against each varying
    parameter (scatter)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    var = varying(rows, columns) or columns[:1]
    ok = [r for r in rows if r["status"] == "ok"]
    metrics = [m for m in metrics if any(m in r["metrics"] for r in ok)] or list(PLOT_METRICS)
    grid2 = _is_grid(rows, var)
    ncol = 2 if len(metrics) > 1 else 1
    nrow = math.ceil(len(metrics) / ncol)
    if len(var) == 1 or grid2:
        fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.0 * nrow), squeeze=False)
        for ax, m in zip(axes.flat, metrics):
            (_heatmap if grid2 else _curve)(ax, rows, var, m)
    else:
        fig, axes = plt.subplots(len(metrics), len(var), figsize=(3.2 * len(var), 2.4 * len(metrics)), squeeze=False)
        for i, m in enumerate(metrics):
            for j, p in enumerate(var):
                _curve(axes[i, j], rows, [p], m, line=False)
    for ax in list(axes.flat)[len(metrics) :] if (len(var) == 1 or grid2) else []:
        ax.set_visible(False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _positions(values):
    """Numeric axis positions of parameter values (enumeration names -> 0, 1, ...) and tick labels."""
    try:
        return [float(v) for v in values], None
    except (TypeError, ValueError):
        labels = sorted({str(v) for v in values})
        return [labels.index(str(v)) for v in values], labels


def _curve(ax, rows, var, metric, line=True):
    p = var[0]
    pts = sorted(
        ((r["point"].get(p), r) for r in rows if r["point"].get(p) is not None),
        key=lambda x: str(x[0]) if isinstance(x[0], str) else x[0],
    )
    xs, labels = _positions([v for v, _ in pts])
    good = [(x, r["metrics"].get(metric)) for x, (_, r) in zip(xs, pts) if r["status"] == "ok"]
    bad = [x for x, (_, r) in zip(xs, pts) if r["status"] != "ok"]
    if good:
        gx, gy = zip(*[(x, float(y)) for x, y in good if y is not None])
        ax.plot(gx, gy, "o-" if line else "o", ms=3, lw=1)
    if bad:
        ax.plot(bad, [ax.get_ylim()[0]] * len(bad), "rx", ms=6, label="failed")
        ax.legend(fontsize=7)
    if labels:
        ax.set_xticks(range(len(labels)), labels)
    else:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=7)
    ax.set_xlabel(p, fontsize=8)
    ax.set_ylabel(metric, fontsize=8)
    ax.grid(True, alpha=0.3)


def _heatmap(ax, rows, var, metric):
    xs = sorted({r["point"][var[0]] for r in rows}, key=lambda v: (isinstance(v, str), v))
    ys = sorted({r["point"][var[1]] for r in rows}, key=lambda v: (isinstance(v, str), v))
    z = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        if r["status"] == "ok" and r["metrics"].get(metric) is not None:
            z[ys.index(r["point"][var[1]]), xs.index(r["point"][var[0]])] = float(r["metrics"][metric])
    im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
    ax.figure.colorbar(im, ax=ax)
    step_x, step_y = max(1, len(xs) // 8), max(1, len(ys) // 8)
    ax.set_xticks(
        range(0, len(xs), step_x), [f"{v:g}" if not isinstance(v, str) else v for v in xs[::step_x]], fontsize=7
    )
    ax.set_yticks(
        range(0, len(ys), step_y), [f"{v:g}" if not isinstance(v, str) else v for v in ys[::step_y]], fontsize=7
    )
    ax.set_xlabel(var[0], fontsize=8)
    ax.set_ylabel(var[1], fontsize=8)
    ax.set_title(metric, fontsize=9)
