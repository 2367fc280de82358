"""The contacts' dashpots over a DEM step: explicit, or exponential (``dem.dashpot``).

The paper's constants are over-damped (damping ratio ~1.6 normal, ~2.9 tangential for a bead
pair), and with the dashpot explicit its damping, not its spring, bounds the step
(``timestep``): 4.1e-5 s for the 5 mm beads, a contact period of 5 ms.

``explicit`` (``ExplicitDashpot``): the force c v with this step's relative velocity, as it
always was.

``exponential`` (``ExponentialDashpot``): each contact's dashpot c is replaced by

    c_eff = c phi(X),   phi(X) = (1 - exp(-X)) / X,   X = dt (S_i + S_j)

with S_i = max(sum over i's contacts of c / m_i, c / m_i) the damping rate of particle i [1/s]
(for the tangential dashpot the mobility of the contact point, 1 / m_i + r_i^2 / I_i, in place
of 1 / m_i; a wall's S is 0), the sums those of the step before, and the contact's own c in
them at least.  For a single contact X = dt c / m* and the explicit force c_eff w over the step
takes the relative velocity w of a dashpot alone from w to w exp(-X): the exact decay, at any
step, instead of the explicit one's 1 - X (unstable past X = 2).  With several contacts each
is slowed by both particles' total damping, so that dt sum_j c_eff / m_i <= 1 - exp(-dt S_i)
< 1 for every particle: the damping stays stable at any step (Gershgorin), and the step is
the spring's and the contact's resolution (~6x the explicit one for the paper's beads).

Why this and not a dashpot implicit in each particle's own velocity (the block-Jacobi
linearly implicit step, tried first): it is a pairwise force, so momentum is kept to round-off
and particles in contact that move together feel no damping.  The block-Jacobi step treats a
particle's partners as held: two touching beads pushed by a force accelerated at 0.60 of
F / 2m (test_dashpot.py), a cloud in contact would fall and a hopper discharge slowly.

What it costs: a contact of the paper's beads lasts ~1.5 ms (the force clipped at zero ends it
long before the 5 ms period), 6 steps of 2.4e-4 s, so where in a step it begins matters.
Averaged over that phase, a head-on impact at 0.5 m/s rebounds with e = 0.152 from a wall and
0.133 from a bead (the exact ODE: 0.115 and 0.069; the explicit scheme at 4.1e-5 s: 0.111 and
0.063); at 1.2e-4 s, 0.131 and 0.093 (test_dashpot.py).  The beads still lose over 80 % of
their approach speed; settled beds keep their height within 1-2 % (settle-slab, settle-box);
sliding is the same Coulomb force (a sliding contact's dashpot is capped by mu F_n in both).
It is therefore a choice, not the default: a faster step for runs where a rebound of a few
per cent of the impact speed does not matter.

``exponential-tangential`` (``TangentialExponentialDashpot``): the tangential dashpot alone is
slowed so, by phi(dt (S_t,i + S_t,j)); the normal one is the explicit one.  The over-damped
tangential mode (zeta ~ 2.9) then no longer sets the step; the normal mode's explicit bound
(zeta ~ 1.6) does: 8.2e-5 s for the paper's beads, twice the explicit step.  A head-on impact
is the explicit scheme at that step, to round-off: e = 0.106 from a wall and 0.057 from a bead
(explicit at 4.1e-5 s: 0.111, 0.063; exact 0.115, 0.069), the contact 3.21 against 3.28 ms.
Oblique impacts that stick (20 deg from the normal) or slide (70 deg) keep their rebound's
tangential velocity and spin within 2 % of the converged scheme; the passage from sticking to
sliding, near 45 deg, moves (at 45 deg v_t / v_t0 0.697 and omega R / v_t0 0.758 against 0.594
and 1.014 converged), as the tangential dashpot is slowed by phi(X) ~ 0.8 (X ~ 0.5).  settle-slab's
bed is the explicit scheme's within the seeds' spread (5 seeds: h99 0.08034 +- 0.00043 against
0.08046 +- 0.00064 m, solid fraction 0.504 both).  The force kernel costs ~40 % more a step than
the explicit one (49 -> 69 us on the 2D hopper's state at 0.6 s; 57 us with the expm1 of phi
replaced by a cheap stand-in, an experiment: the libm call is most of it), so the DEM takes
0.7-0.8 of the explicit time per simulated second (the 2D hopper's DEM 2.6 -> 1.9-2.1 s,
settle-box's run 31.6 -> 24.6 s: its dense bed has more contacts a particle, each one's phi an
expm1).
"""
from __future__ import annotations

import math
from collections import namedtuple

from .._numba import law_dispatcher, njit

ExplicitDashpot = namedtuple("ExplicitDashpot", "unused")
ExponentialDashpot = namedtuple("ExponentialDashpot", "unused")
TangentialExponentialDashpot = namedtuple("TangentialExponentialDashpot", "unused")

DASHPOTS = {"explicit": ExplicitDashpot(0), "exponential": ExponentialDashpot(0),
            "exponential-tangential": TangentialExponentialDashpot(0)}
EXACT_MODES = {ExplicitDashpot: (), ExponentialDashpot: ("normal", "tangential"),
               TangentialExponentialDashpot: ("tangential",)}
"""The contact modes whose dashpot the scheme decays exactly, so that the spring alone bounds
their step (``timestep``).  A scheme with any keeps each particle's damping rates S_n, S_t
(particles x 2, [1/s]) and two more columns a list entry (``PAIR_COLUMNS``)."""
PAIR_COLUMNS = {cls: 8 if modes else 6 for cls, modes in EXACT_MODES.items()}
"""Columns of ``NeighborList.pair``: force and torque (6), then each entry's active dashpots
c_n, c_t (0 where the contact is clipped or slides) for the particle's damping rates."""


def keeps_rates(name: str) -> bool:
    """Whether the scheme named ``name`` (``dem.dashpot``) keeps the particles' damping rates."""
    return bool(EXACT_MODES[type(DASHPOTS[name])])


def exact_modes(name: str) -> tuple:
    """``EXACT_MODES`` of the scheme named ``name`` (``dem.dashpot``)."""
    return EXACT_MODES[type(DASHPOTS[name])]


@njit
def decay_factor(x):
    """phi(x) = (1 - exp(-x)) / x [-], 1 at x = 0 (its series below 1e-4, where the quotient
    loses digits)."""
    if x < 1e-4:
        return 1.0 - 0.5 * x + x * x / 6.0
    return -math.expm1(-x) / x


# -- the scales of one contact's dashpots ----------------------------------------------------
@njit
def _unit_scales(dp, dt, cn, ct, rates_i, rates_j, mob_i, mob_j):
    return 1.0, 1.0


@njit
def _scale(mode, dt, c, rates_i, rates_j, mob_i, mob_j):
    """phi(X), X = dt (S_i + S_j) of one mode (0 normal, 1 tangential), each particle's S at least
    this contact's own c times its mobility (module docstring)."""
    return decay_factor(dt * (max(rates_i[mode], c * mob_i[mode]) + max(rates_j[mode], c * mob_j[mode])))


@njit
def _exponential_scales(dp, dt, cn, ct, rates_i, rates_j, mob_i, mob_j):
    return _scale(0, dt, cn, rates_i, rates_j, mob_i, mob_j), _scale(1, dt, ct, rates_i, rates_j, mob_i, mob_j)


@njit
def _tangential_scales(dp, dt, cn, ct, rates_i, rates_j, mob_i, mob_j):
    return 1.0, _scale(1, dt, ct, rates_i, rates_j, mob_i, mob_j)


dashpot_scales = law_dispatcher("dashpot_scales", 7, {ExplicitDashpot: _unit_scales,
                                                      ExponentialDashpot: _exponential_scales,
                                                      TangentialExponentialDashpot: _tangential_scales})
"""dashpot_scales(dp, dt, cn, ct, rates_i, rates_j, mob_i, mob_j): the factors (normal, tangential)
on a contact's dashpots; ``rates_*`` the particles' (S_n, S_t) of the step before, ``mob_*``
their mobilities (1 / m, 1 / m + r^2 / I), zeros for a wall or a fixed particle."""


# -- what the scheme keeps: two numbers a row (a particle's rates, a list entry's active dashpots) --
RATES, ACTIVE = 0, 6
"""The columns where the rates (S_n, S_t) sit in the rates array and the active (c_n, c_t) in
``NeighborList.pair``."""


@njit
def _zeros(dp, a, row, col):
    return 0.0, 0.0


@njit
def _read(dp, a, row, col):
    return a[row, col], a[row, col + 1]


read_two = law_dispatcher("read_two", 3, {ExplicitDashpot: _zeros, ExponentialDashpot: _read,
                                          TangentialExponentialDashpot: _read})
"""read_two(dp, a, row, col): (a[row, col], a[row, col + 1]) where the scheme keeps them, else zeros
(the explicit scheme keeps nothing: its arrays have no such columns)."""


@njit
def _skip(dp, a, row, col, x, y):
    pass


@njit
def _write(dp, a, row, col, x, y):
    a[row, col] = x
    a[row, col + 1] = y


write_two = law_dispatcher("write_two", 5, {ExplicitDashpot: _skip, ExponentialDashpot: _write,
                                            TangentialExponentialDashpot: _write})
"""write_two(dp, a, row, col, x, y): a[row, col], a[row, col + 1] = x, y where the scheme keeps them."""
