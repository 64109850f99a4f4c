"""The co-simulation master on fmpy's FMU2Slave: a fixed-step Gauss-Seidel run of a system (imports
system/ only).

runner.py      Runner, ReusingRunner, simulate_case: a run's phases in order (the scheme: its docstring)
instances.py   one FMU file (Model), one instance (FmuInstance, its step plan), SimulationError
fmilog.py      the one process-wide FMI logger of all fmpy instances
wiring.py      the buses and the connections of a run
rates.py       the multi-rate policy: which instance is stepped every how many base steps
loop.py        the initialization passes and the step loop at those rates
steploop.py    the step loop, generated for the run as straight-line Python
recording.py   the Result, the recorded columns, the result table
values.py      values as users give them: enumeration items, booleans, --set
standin.py     Python stand-ins for an FMU instance (a development controller; the drive's driver)
"""
