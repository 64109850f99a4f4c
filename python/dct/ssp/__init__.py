"""The SSP 1.0 system files (imports system/ and cosim/: the SSVs carry the runner's consistent
initial inputs). `python -m dct.ssp` writes fmus/DualClutchTransmission{,_ideal}.ssp.

writer.py   the archives: SystemStructure.ssd, the FMUs, one parameter set per case; main
reader.py   an archive read back into a system definition, its FMUs and a parameter set
__main__.py python -m dct.ssp
"""
