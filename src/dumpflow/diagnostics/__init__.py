"""Diagnostics computed from the model state: beds, deposits, energy, overlaps."""
