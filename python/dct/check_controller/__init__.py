"""The controller contract check (imports system/): `python -m dct.check_controller FMU
[--actuation hydraulic|ideal]` tells whether a replacement controller FMU fits
(docs/CONTROLLER_CONTRACT.md).

checks.py    the rules, the findings, the report and main
__main__.py  python -m dct.check_controller
"""
