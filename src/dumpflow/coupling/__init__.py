"""Coupling of the particles and the water (SPEC §2): void fraction, drag
laws, interpolation between grid and particles, and the coupled step."""
