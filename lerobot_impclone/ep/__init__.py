"""Equilibrium-point model and particle-filter estimator (NumPy/numba only)."""
