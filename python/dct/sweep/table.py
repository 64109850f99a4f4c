"""A sweep's table (sweep.py docstring, "Files in the output folder"): results.csv, one flat row
per run, and results.parquet beside it when pyarrow is installed."""

from __future__ import annotations

import os
import pathlib

#: Columns that measure time or place, not the model: excluded when runs are compared.
TIMING_COLUMNS = ("wall_time", "real_time_factor", "t_run", "t_cpu", "t_sim", "t_metrics", "worker")


def flatten(row, columns):
    """A journal row as one flat record: parameters (None when the point does not set it), metrics."""
    out = dict(key=row["key"], case=row["case"], status=row["status"])
    for c in columns:
        out[c] = row["point"].get(c)
    out.update(row.get("metrics", {}))
    for c in ("t_run", "t_cpu", "t_sim", "t_metrics", "worker", "error"):
        out[c] = row.get(c, "")
    return out


def write_table(path, rows, columns):
    """results.csv at `path`, and results.parquet beside it when pyarrow is installed."""
    import csv

    flat = [flatten(r, columns) for r in rows]
    header = list(dict.fromkeys(k for r in flat for k in r))
    tmp = pathlib.Path(str(path) + ".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header, restval="")
        w.writeheader()
        for r in flat:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    os.replace(tmp, path)
    write_parquet(pathlib.Path(path).with_suffix(".parquet"), flat, header)


def write_parquet(path, flat, header):
    """The table as Parquet (pyarrow, the [parquet] extra; nothing without it). A column is
    float64 when its values are numbers (Integers of a point included), bool when they are
    booleans, else string; a blank (a parameter the point leaves at the case's value, a metric of
    a failed run) is null, so pandas reads NaN/None where the CSV has an empty cell."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return
    arrays = {}
    for name in header:
        values = [None if r.get(name) in ("", None) else r[name] for r in flat]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, bool) for v in present):
            arrays[name] = pa.array(values, pa.bool_())
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            arrays[name] = pa.array([None if v is None else float(v) for v in values], pa.float64())
        else:
            arrays[name] = pa.array([None if v is None else str(v) for v in values], pa.string())
    tmp = pathlib.Path(str(path) + ".tmp")
    pq.write_table(pa.table(arrays), tmp)
    os.replace(tmp, path)
