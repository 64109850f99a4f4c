"""Parameter sweeps, serial or on Dask: `dct sweep` (imports system/, cosim/ and analysis/). The
design, keys, resume, files and execution model: sweep.py's docstring.

sweep.py      the Sweep: its tasks and keys, the journal, the resume
design.py     the settable parameters and their canonical values (ParameterSpace), the designs
task.py       the Task and run_task, what a worker runs; the worker's runner cache
execution.py  execute: serially or on a Dask client; dask_client, WORKER_CONFIG
fmustore.py   the FMU files carried to the workers by value (SHA-256), never by path
table.py      results.csv and results.parquet
plot.py       sweep.png
cli.py        `dct sweep`: its arguments, the points they describe, the sweeps run as they say
"""
