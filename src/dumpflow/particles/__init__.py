"""Solid phase: the discrete element method (SPEC §1)."""
from .contact_laws import CONTACT_LAWS, HertzMindlin, LinearSpringDashpot
from .fixed import FixedParticleLine
from .insertion import RandomFill, random_fill
from .particle_set import ParticleSet
from .tangential import ConstantRollingTorque, NoRollingResistance
from .walls import BoxWalls, PlaneWall, PolygonWall, SegmentWall

__all__ = ["CONTACT_LAWS", "HertzMindlin", "LinearSpringDashpot", "FixedParticleLine", "RandomFill",
           "random_fill", "ParticleSet", "ConstantRollingTorque", "NoRollingResistance", "BoxWalls",
           "PlaneWall", "PolygonWall", "SegmentWall"]
