"""`dct simulate`: the reference cases and the drive, run and reported (imports system/, cosim/ and
analysis/).

cli.py    its arguments, the --set and --rate items, the run they ask for
cases.py  the reference cases: one runner per system, each case's CSV, plot and metrics.md
drive.py  the 30 s drive: the driver block (pedal profile, shift schedule), its run and report
"""
