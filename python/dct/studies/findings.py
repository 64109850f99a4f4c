"""W2011's shift-control findings as distributions (docs/MODEL.md §4): `python -m dct study findings`.

The post-lock-up oscillation of this almost undamped driveline depends on where in the 38 Hz
ripple the clutch locks, so one run proves nothing. The study runs the four upshift cases of
dct/system/definition.py (ORDER) at the same Monte Carlo points (common random numbers: case
differences are not sampling noise):

* the lock instant: controller.inertia_phase_time ~ U(0.27, 0.33) s;
* the hardware: ±3 % uniform on the ClutchHydraulics parameters the hydraulics study found
  dominant (solenoid force gain, piston area, feedback area difference, spool and return-spring
  preloads, return-spring stiffness), drawn independently for the two clutch circuits (two
  valves, two pistons), and on the line pressure, drawn once for both (one pump). Only the plant
  changes: the controller keeps its nominal current map, as a production calibration would.

It reports medians and quartiles of the docs/MODEL.md §5 metrics per case, box plots (W2011 Figs.
10-13 as one picture), and checks the findings (FINDINGS below); `--update-docs` writes the
tables into docs/VALIDATION.md between its `<!-- findings:... -->` markers.

python -m dct study findings [--samples 40] [--seed 1] [--preset table2-fit] [--set INST.VAR=VALUE ...]
                             [--serial | --scheduler ADDRESS | --workers N] [--out DIR] [--update-docs]
"""

from __future__ import annotations

import math
import pathlib
import shutil
import sys

import numpy as np

from ..sweep.cli import run_sweeps
from ..sweep.design import ParameterSpace
from ..sweep.sweep import Sweep
from ..system.definition import CASES, REPO
from .docs import VALIDATION, write_block

ORDER = ("ideal", "hydraulic", "balanced", "overestimate")
LOCK_INSTANT = ("controller.inertia_phase_time", 0.27, 0.33)
TOLERANCE = 0.03
PER_CLUTCH = (
    "solenoid_force_gain",
    "piston_area",
    "feedback_area_difference",
    "spool_spring_preload",
    "return_spring_preload",
    "return_spring_stiffness",
)
COMMON = ("supply_pressure",)
CLUTCHES = ("clutch1_hydraulics", "clutch2_hydraulics")
DOCS = VALIDATION

# metric: (scale, unit, format, label)
METRICS = {
    "post_lockup_pp_wheel": (1, "rad/s²", "{:.1f}", "post-lock-up p-p wheel acc."),
    "post_lockup_pp_vehicle": (1, "m/s²", "{:.2f}", "post-lock-up p-p vehicle acc."),
    "shift_duration": (1e3, "ms", "{:.0f}", "shift (command → lock-up)"),
    "inertia_phase_duration": (1e3, "ms", "{:.0f}", "inertia phase"),
    "torque_hole_pct": (1, "%", "{:.1f}", "torque hole"),
    "max_abs_jerk": (1, "m/s³", "{:.0f}", "largest jerk"),
    "engine_torque_ripple_inertia": (1, "N·m", "{:.1f}", "engine torque > 20 Hz, inertia phase (p-p)"),
    "slip_ripple_inertia": (1, "rad/s", "{:.2f}", "slip > 20 Hz, inertia phase (p-p)"),
    "clutch2_friction_energy": (1, "J", "{:.0f}", "friction energy, clutch 2"),
}
BOXES = (
    "post_lockup_pp_wheel",
    "shift_duration",
    "torque_hole_pct",
    "engine_torque_ripple_inertia",
    "slip_ripple_inertia",
    "clutch2_friction_energy",
)


# ---- the design -------------------------------------------------------------------------------------


def design(samples: int, seed: int, nominal: dict) -> list[dict]:
    """The Monte Carlo points, one per sample, for the hydraulic system (the ideal cases use the
    lock-instant draw alone: `points_for`). nominal: {instance.variable: nominal value} of the
    toleranced parameters. numpy's PCG64(seed), one draw per axis per sample in a fixed order, so
    a seed gives the same points on every machine."""
    rng = np.random.Generator(np.random.PCG64(seed))
    name, lo, hi = LOCK_INSTANT
    points = [{name: float(x)} for x in rng.uniform(lo, hi, samples)]
    for p in PER_CLUTCH:
        for c in CLUTCHES:
            factors = rng.uniform(1 - TOLERANCE, 1 + TOLERANCE, samples)
            for point, f in zip(points, factors):
                point[f"{c}.{p}"] = f * nominal[f"{c}.{p}"]
    for p in COMMON:
        factors = rng.uniform(1 - TOLERANCE, 1 + TOLERANCE, samples)
        for point, f in zip(points, factors):
            for c in CLUTCHES:
                point[f"{c}.{p}"] = f * nominal[f"{c}.{p}"]
    return points


def points_for(case: str, points: list[dict]) -> list[dict]:
    """The points of a case: the variables of instances its system has."""
    if CASES[case].system == "hydraulic":
        return points
    return [{n: v for n, v in p.items() if n.partition(".")[0] not in CLUTCHES} for p in points]


def nominal_values(space: ParameterSpace, case="hydraulic") -> dict:
    return {f"{c}.{p}": space.numeric_nominal(f"{c}.{p}", case) for c in CLUTCHES for p in PER_CLUTCH + COMMON}


def sweeps(samples, seed, out_dir, preset=None, stop_time=3.0, step=1e-4, fmu_dir=None, overrides=None) -> dict:
    """case -> Sweep (results under out/<case>/). overrides: {instance.variable: value} for every
    case (a variant of the controller or the plant), over the case's own parameters; variables of
    instances a case's system lacks are left out there."""
    space = ParameterSpace("hydraulic", fmu_dir)
    points = design(samples, seed, nominal_values(space))
    fixed = dict(overrides or {})
    if preset:
        fixed["powertrain.parameter_preset"] = preset
    out = {}
    for case in ORDER:
        own = {
            n: v for n, v in fixed.items() if CASES[case].system == "hydraulic" or n.partition(".")[0] not in CLUTCHES
        }
        out[case] = Sweep(
            case,
            points_for(case, points),
            pathlib.Path(out_dir) / case,
            fixed=own,
            stop_time=stop_time,
            step=step,
            fmu_dir=fmu_dir,
        )
    return out


# ---- statistics and the findings ------------------------------------------------------------------


def values(rows, metric) -> np.ndarray:
    a = np.array([r["metrics"].get(metric, math.nan) for r in rows if r["status"] == "ok"], float)
    return a[np.isfinite(a)]


def quartiles(rows, metric):
    a = values(rows, metric)
    if a.size == 0:
        return (math.nan,) * 3
    return tuple(float(x) for x in np.percentile(a, (25, 50, 75)))


def median(rows, metric):
    return quartiles(rows, metric)[1]


def _ms(x):
    return f"{1e3 * x:.0f} ms"


def findings(rows: dict) -> list[tuple[str, bool, str]]:
    """(finding, holds, the numbers) for every criterion: W2011's orderings on the medians of the
    post-lock-up p-p wheel acceleration, the shift durations, the torque hole, and the cleanliness
    of every sample (no failed run, no lock chatter, no engine-torque chatter)."""
    pp = {c: median(rows[c], "post_lockup_pp_wheel") for c in ORDER}
    dur = {c: median(rows[c], "shift_duration") for c in ORDER}
    hydraulic_cases = [c for c in ORDER if CASES[c].system == "hydraulic"]
    out = [
        ("ideal: post-lock-up p-p ≤ 12 rad/s² (W2011 Fig. 10: ~10)", pp["ideal"] <= 12.0, f"{pp['ideal']:.1f}"),
        (
            "hydraulic > ideal (Fig. 11 vs 10)",
            pp["hydraulic"] > pp["ideal"],
            f"{pp['hydraulic']:.1f} vs {pp['ideal']:.1f}",
        ),
        (
            "balanced ≤ 0.6 × hydraulic (Fig. 12 vs 11)",
            pp["balanced"] <= 0.6 * pp["hydraulic"],
            f"{pp['balanced']:.1f} vs 0.6 × {pp['hydraulic']:.1f} = {0.6 * pp['hydraulic']:.1f}",
        ),
        (
            "balanced < ideal (Fig. 12: the smallest of all)",
            pp["balanced"] < pp["ideal"],
            f"{pp['balanced']:.1f} vs {pp['ideal']:.1f}",
        ),
        (
            "overestimate ≥ 1.3 × balanced (Fig. 13 vs 12)",
            pp["overestimate"] >= 1.3 * pp["balanced"],
            f"{pp['overestimate']:.1f} vs 1.3 × {pp['balanced']:.1f} = {1.3 * pp['balanced']:.1f}",
        ),
        ("ideal shift 300–420 ms (Fig. 10: ~350 ms)", 0.300 <= dur["ideal"] <= 0.420, _ms(dur["ideal"])),
        (
            "hydraulic shift 380–480 ms (Fig. 11: ~100 ms preparation + ~350 ms)",
            0.380 <= dur["hydraulic"] <= 0.480,
            _ms(dur["hydraulic"]),
        ),
        (
            "balanced shift longer than hydraulic, under 600 ms (Fig. 12: > 400 ms)",
            dur["hydraulic"] < dur["balanced"] < 0.600,
            f"{_ms(dur['balanced'])} vs {_ms(dur['hydraulic'])}",
        ),
    ]
    holes = {c: median(rows[c], "torque_hole_pct") for c in hydraulic_cases}
    out.append(
        (
            "torque hole ≤ 20 % in the hydraulic cases",
            all(h <= 20.0 for h in holes.values()),
            ", ".join(f"{c} {h:.1f} %" for c, h in holes.items()),
        )
    )
    failed = {c: sum(r["status"] != "ok" for r in rows[c]) for c in ORDER}
    out.append(("no failed sample", not any(failed.values()), ", ".join(f"{c} {n}" for c, n in failed.items())))
    chatter = {
        c: int(sum(max(r["metrics"].get("lock_chatter", 0), 0) for r in rows[c] if r["status"] == "ok")) for c in ORDER
    }
    out.append(
        ("no lock chatter in any sample", not any(chatter.values()), ", ".join(f"{c} {n}" for c, n in chatter.items()))
    )
    ripple = {c: float(np.max(values(rows[c], "engine_torque_ripple_inertia"), initial=-math.inf)) for c in ORDER}
    out.append(
        (
            "no engine-torque chatter: > 20 Hz part ≤ 20 N·m p-p in the inertia phase of every sample",
            all(r <= 20.0 for r in ripple.values()),
            "largest: " + ", ".join(f"{c} {r:.1f}" for c, r in ripple.items()),
        )
    )
    return out


# ---- the report -------------------------------------------------------------------------------------


def _fmt(metric, x):
    scale, _, fmt, _ = METRICS[metric]
    return "–" if x is None or not math.isfinite(x) else fmt.format(scale * x)


def table(rows: dict) -> str:
    """Medians (quartiles) per case, one row per metric."""
    head = "| metric | " + " | ".join(ORDER) + " |\n|---|" + "---:|" * len(ORDER)
    lines = [head]
    for m, (_, unit, _, label) in METRICS.items():
        cells = []
        for c in ORDER:
            q1, q2, q3 = quartiles(rows[c], m)
            cells.append(f"{_fmt(m, q2)} ({_fmt(m, q1)}–{_fmt(m, q3)})")
        lines.append(f"| {label} [{unit}] | " + " | ".join(cells) + " |")
    n = {c: sum(r["status"] == "ok" for r in rows[c]) for c in ORDER}
    lines.append("| samples (ok / run) | " + " | ".join(f"{n[c]} / {len(rows[c])}" for c in ORDER) + " |")
    return "\n".join(lines)


def findings_table(rows: dict) -> str:
    lines = ["| finding | holds | medians |", "|---|---|---|"]
    for text, ok, numbers in findings(rows):
        lines.append(f"| {text} | {'yes' if ok else '**no**'} | {numbers} |")
    return "\n".join(lines)


def report(rows: dict, samples, seed, preset, command) -> str:
    return (
        f"Medians (quartiles) over {samples} Monte Carlo samples per case (seed {seed}, preset "
        f"{preset or 'table1'}): lock instant `{LOCK_INSTANT[0]}` ~ U({LOCK_INSTANT[1]}, {LOCK_INSTANT[2]}) s, "
        f"±{100 * TOLERANCE:g} % uniform on {', '.join(PER_CLUTCH)} (each clutch circuit drawn independently) "
        f"and on the line pressure (one draw for both). The same points in every case.\n\n"
        f"    {command}\n\n{table(rows)}\n\n{findings_table(rows)}\n"
    )


def plot(path, rows: dict, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    rng = np.random.Generator(np.random.PCG64(0))  # jitter of the sample dots only
    for ax, m in zip(axes.flat, BOXES):
        scale, unit, _, label = METRICS[m]
        data = [scale * values(rows[c], m) for c in ORDER]
        ax.boxplot(data, widths=0.5, showfliers=False, medianprops=dict(color="k", lw=1.5))
        ax.set_xticks(range(1, len(ORDER) + 1), ORDER)
        for k, d in enumerate(data, start=1):
            ax.plot(k + rng.uniform(-0.15, 0.15, d.size), d, ".", color=f"C{k - 1}", alpha=0.6, ms=5)
        ax.set_title(f"{label} [{unit}]", fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    ax = axes.flat[0]
    ax.axhline(10.0, color="0.4", ls=":", lw=1)
    ax.text(0.55, 10.0, "W2011 Fig. 10: ~10", fontsize=8, va="bottom", color="0.3")
    ax = axes.flat[1]
    for lo, hi, k in ((300, 420, 1), (380, 480, 2)):
        ax.plot([k - 0.3, k + 0.3], [lo, lo], color="0.5", lw=1)
        ax.plot([k - 0.3, k + 0.3], [hi, hi], color="0.5", lw=1)
    ax.axhline(600, color="0.5", ls=":", lw=1)
    axes.flat[2].axhline(20, color="0.5", ls=":", lw=1)
    axes.flat[3].axhline(20, color="0.5", ls=":", lw=1)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def update_docs(text: str, preset=None, path=DOCS):
    """Replace the block between `<!-- findings:<preset>:begin -->` and `...:end -->` in `path`."""
    write_block(path, f"findings:{preset or 'table1'}", text)


def run(args) -> dict:
    """Runs the study the way the execution arguments say; returns case -> rows."""
    from ..cosim.values import parse_set  # here: fmpy is not needed to parse the command line

    default = REPO / "results" / "studies" / ("findings" + (f"-{args.preset}" if args.preset else ""))
    out = pathlib.Path(args.out or default)

    studies = sweeps(
        args.samples,
        args.seed,
        out,
        args.preset,
        args.stop,
        args.step,
        args.fmu_dir,
        parse_set(getattr(args, "set", None) or []),
    )
    rows = run_sweeps(list(studies.values()), args)
    return dict(zip(studies, rows)), out


def main(args) -> int:
    if args.update_docs and getattr(args, "set", None):
        print(
            "dct study findings: --update-docs writes the shipped controller's tables; not with --set", file=sys.stderr
        )
        return 2
    rows, out = run(args)
    preset = args.preset
    variant = "".join(f" --set {s}" for s in getattr(args, "set", None) or [])
    command = (
        f"python -m dct study findings --samples {args.samples} --seed {args.seed}"
        + (f" --preset {preset}" if preset else "")
        + variant
    )
    text = report(rows, args.samples, args.seed, preset, command)
    (out / "findings.md").write_text(text)
    plot(
        out / "findings.png",
        rows,
        f"W2011 Figs. 10–13 over {args.samples} Monte Carlo samples per case "
        f"(lock instant, ±3 % hydraulic tolerances; preset {preset or 'table1'})",
    )
    print(text)
    if args.update_docs:
        update_docs(text, preset)
        image = DOCS.parent / "img" / f"findings{'-' + preset if preset else ''}.png"
        shutil.copyfile(out / "findings.png", image)
        print(f"updated {DOCS} and {image}")
    print(f"wrote {out}/findings.md and {out}/findings.png")
    return 0
