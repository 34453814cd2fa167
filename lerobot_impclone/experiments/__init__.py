"""Reproductions of the paper's experiments on the simulated bilateral pair (scripts/exp*_*.py drive them)."""
