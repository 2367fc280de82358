"""Pressure projection: the discrete problem and its two solvers."""
from .hsmac import HSMAC
from .multigrid import MultigridPCG
from .operator import PressureProblem

__all__ = ["HSMAC", "MultigridPCG", "PressureProblem"]
