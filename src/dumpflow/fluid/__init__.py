"""The liquid phase (SPEC §3): volume-averaged incompressible flow of water
and air on a staggered grid, a VOF free surface and k-epsilon turbulence."""
