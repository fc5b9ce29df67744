"""Co-simulation of the five-bar robot: fmpy master, scenarios, experiments, sweeps, plots.

Entry point: ``python -m co_sim`` (see co_sim/README.md for the log contract).
"""
