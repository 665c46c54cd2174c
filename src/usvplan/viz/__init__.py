"""Plotting. matplotlib is imported inside functions only."""
