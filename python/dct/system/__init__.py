"""What is simulated (the bottom layer: imports nothing else of dct).

definition.py  the one definition of the systems (instances in Gauss-Seidel order, connections),
               the reference cases of docs/MODEL.md §4, where the checkout and the FMUs are
contract.py    the controller contract: the variables a replacement controller FMU must provide
"""
