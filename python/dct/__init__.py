"""dct: co-simulation of the dual-clutch-transmission FMUs (W2011) with fmpy.

Rooms (subpackages; each one's docstring lists its modules) in layers, bottom up. A room imports
only from rooms of lower layers, those named on its line, so every import between rooms goes one
way:

0  system/            what is simulated: the systems, the cases, the controller contract
1  cosim/             the co-simulation master: Runner, the step loop, its multi-rate policy   (system)
1  analysis/          the metrics and plots of a run's Result                                 (none)
2  simulate/          `dct simulate`: the reference cases and the drive         (system, cosim, analysis)
2  ssp/               the SSP files: `python -m dct.ssp`                        (system, cosim)
2  check_controller/  the controller contract check: `python -m dct.check_controller`   (system)
2  sweep/             parameter sweeps, serial or on Dask                       (system, cosim, analysis)
3  studies/           the shipped sweep studies: `dct study`                    (system, cosim, sweep)
4  cli.py             the `dct` command (= `python -m dct`): parser and dispatch (simulate, sweep, studies)

The benchmarks are not part of the package: benches/ in the checkout.
"""
