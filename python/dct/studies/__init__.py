"""The shipped sweep studies: `dct study gain|hydraulics|findings` (imports sweep/ and what it
builds on).

cli.py         the arguments and the run of a study
gain.py        W2011 Fig. 13 as a curve: metrics against the torque-estimate gain
hydraulics.py  W2011 Fig. 7 through the system: each hydraulic parameter -10 % / +10 %
findings.py    W2011 Figs. 10-13 as distributions over the lock instant and hydraulic tolerances
units.py       units and formats of the metrics in the gain and hydraulics tables
"""
