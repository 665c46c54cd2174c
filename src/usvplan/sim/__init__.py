"""Scenarios, moving obstacles and the closed-loop simulator."""
