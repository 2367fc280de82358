"""The three models and the contract they share (``contract``): ``DEMModel`` (the particles),
``FluidModel`` (the water and air), ``CoupledModel`` (both, two ways, one step as named phases)."""
from .coupled import CoupledModel
from .dem import DEMModel
from .fluid import FluidModel, NoCoupling, VoidFractionInput

__all__ = ["CoupledModel", "DEMModel", "FluidModel", "NoCoupling", "VoidFractionInput"]
