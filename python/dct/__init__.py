"""dct: co-simulation of the dual-clutch-transmission FMUs (W2011) with fmpy.

system.py   the one definition of the systems: instances, connections, the cases of docs/MODEL.md §4
runner.py   fixed-step Gauss-Seidel co-simulation master on fmpy's FMU2Slave
ssp.py      writes fmus/DualClutchTransmission.ssp and fmus/DualClutchTransmission_ideal.ssp
metrics.py  the shift-quality metrics of docs/MODEL.md §5
plots.py    W2011 Figs. 10-13 style plots
cli.py      `python -m dct simulate ...`
"""
