"""W2011's findings over distributions (dct/studies/findings.py, `python -m dct study findings`): a smaller
version of the shipped study (12 Monte Carlo samples per case instead of 40) run on a Dask
LocalCluster of two worker processes, every finding asserted; and the study's design.

The orderings are asserted on medians over the same points in every case (lock instant and ±3 %
hydraulic tolerances), never on one run: one run's post-lock-up p-p depends on where in the 38 Hz
ripple the clutch locks.
"""

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.studies import findings  # noqa: E402
from dct.sweep.design import ParameterSpace  # noqa: E402

SAMPLES = 12


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("findings")
    args = SimpleNamespace(
        samples=SAMPLES,
        seed=1,
        preset=None,
        stop=3.0,
        step=1e-4,
        fmu_dir=None,
        out=str(out),
        serial=False,
        scheduler=None,
        workers=2,
        no_progress=True,
        retry_failed=False,
    )
    rows, _ = findings.run(args)
    return rows, out


def test_every_finding_holds(study):
    rows, _ = study
    failed = [f"{text}: {numbers}" for text, ok, numbers in findings.findings(rows) if not ok]
    assert not failed, "\n" + "\n".join(failed) + "\n\n" + findings.table(rows)


def test_the_report_and_the_box_plots_are_written(study, tmp_path):
    rows, out = study
    text = findings.report(rows, SAMPLES, 1, None, "python -m dct study findings")
    assert "| post-lock-up p-p wheel acc. [rad/s²] |" in text and text.count("| yes |") == len(findings.findings(rows))
    findings.plot(tmp_path / "f.png", rows, "test")
    assert (tmp_path / "f.png").stat().st_size > 10_000
    for case in findings.ORDER:
        assert (out / case / "results.csv").is_file() and (out / case / "journal.jsonl").is_file()
    doc = tmp_path / "doc.md"
    doc.write_text("a\n<!-- findings:table1:begin -->\nold\n<!-- findings:table1:end -->\nb\n")
    findings.update_docs("new\n", None, doc)
    assert doc.read_text() == "a\n<!-- findings:table1:begin -->\nnew\n<!-- findings:table1:end -->\nb\n"


def test_design_common_points_and_tolerances():
    space = ParameterSpace("hydraulic")
    nominal = findings.nominal_values(space)
    points = findings.design(200, 7, nominal)
    assert points == findings.design(200, 7, nominal), "a seed gives the same points"
    name, lo, hi = findings.LOCK_INSTANT
    t = np.array([p[name] for p in points])
    assert lo <= t.min() and t.max() <= hi and np.ptp(t) > 0.8 * (hi - lo)
    for key, value in nominal.items():
        f = np.array([p[key] for p in points]) / value
        assert np.all(np.abs(f - 1) <= findings.TOLERANCE + 1e-12) and np.ptp(f) > 1.6 * findings.TOLERANCE, key
    p1 = np.array([p["clutch1_hydraulics.piston_area"] for p in points])
    p2 = np.array([p["clutch2_hydraulics.piston_area"] for p in points])
    assert abs(np.corrcoef(p1, p2)[0, 1]) < 0.3, "the two clutch circuits are drawn independently"
    assert all(p["clutch1_hydraulics.supply_pressure"] == p["clutch2_hydraulics.supply_pressure"] for p in points), (
        "one line pressure for both circuits"
    )
    ideal = findings.points_for("ideal", points)
    assert all(set(p) == {name} for p in ideal) and [p[name] for p in ideal] == list(t)
