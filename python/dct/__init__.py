"""dct: co-simulation of the dual-clutch-transmission FMUs (W2011) with fmpy.

system.py   the one definition of the systems: instances, connections, the cases of docs/MODEL.md §4
runner.py   fixed-step Gauss-Seidel co-simulation master on fmpy's FMU2Slave
            (its phases: fmu_instance.py, wiring.py, run_loop.py, recording.py, values.py)
sweep.py    parameter sweeps, serial or on Dask (sweep_design, sweep_task, sweep_exec, sweep_table,
            sweep_plot.py)
ssp.py      writes fmus/DualClutchTransmission.ssp and fmus/DualClutchTransmission_ideal.ssp
metrics.py  the shift-quality metrics of docs/MODEL.md §5
plots.py    W2011 Figs. 10-13 style plots
cli.py      `python -m dct simulate ...`
"""
