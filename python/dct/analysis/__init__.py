"""What a run's Result says (imports nothing else of dct: a Result is read by its columns).

metrics.py  the shift-quality metrics of docs/MODEL.md §5, per shift, and their Markdown table
plots.py    W2011 Figs. 10-13 style plots of a run, and of the whole drive
"""
