"""HSMAC: the paper's pressure-velocity iteration (Hirt & Cook 1972).

Cell by cell, the pressure of cell P is corrected so that its continuity
residual vanishes, and the velocities of its faces are corrected with it:

    R_P = sum_f A_f a_f u_f + V_P d(a)/dt,     dp_P = -omega R_P / sum_f c_f,
    u_f  += +-(dt / rho_f) dp_P / d_f          (outward faces +, inward -)

with the c_f of ``operator.py``.  Sweeping until max |R_P| dt / V_P is below
the tolerance is successive over-relaxation of exactly the pressure system
the multigrid solver solves, so both give the same flow to the tolerance;
HSMAC is kept as the paper's method and as a check, and is slow: its sweeps
grow with the square of the cells across the domain.
"""
from __future__ import annotations


from ..._numba import njit
from .operator import continuity_residual


@njit
def _sweeps(vel, p, diag, rho_face, void_fraction_face, ga, dvoid_dt, dt, omega, tol, max_sweeps):
    u0, u1, u2 = vel
    rho0, rho1, rho2 = rho_face
    void_fraction0, void_fraction1, void_fraction2 = void_fraction_face
    area0, area1, area2 = ga.area
    pdist0, pdist1, pdist2 = ga.pdist
    open0, open1, open2 = ga.open_face
    volume = ga.volume
    nx, ny, nz = ga.n
    gx, gy, gz = ga.g
    err = 0.0
    for sweep in range(max_sweeps):
        err = 0.0
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    dP = diag[i, j, k]
                    if dP == 0.0:
                        continue
                    I, J, K = i + gx, j + gy, k + gz
                    R = continuity_residual(I, J, K, u0, u1, u2, void_fraction0, void_fraction1, void_fraction2,
                                            area0, area1, area2, dvoid_dt, volume)
                    err = max(err, abs(R) * dt / volume[I, J, K])
                    dp = -omega * R / dP
                    p[i, j, k] += dp
                    if open0[I + 1, J, K] > 0.0:
                        u0[I + 1, J, K] += dt / rho0[I + 1, J, K] * dp / pdist0[I + 1]
                    if open0[I, J, K] > 0.0:
                        u0[I, J, K] -= dt / rho0[I, J, K] * dp / pdist0[I]
                    if open1[I, J + 1, K] > 0.0:
                        u1[I, J + 1, K] += dt / rho1[I, J + 1, K] * dp / pdist1[J + 1]
                    if open1[I, J, K] > 0.0:
                        u1[I, J, K] -= dt / rho1[I, J, K] * dp / pdist1[J]
                    if open2[I, J, K + 1] > 0.0:
                        u2[I, J, K + 1] += dt / rho2[I, J, K + 1] * dp / pdist2[K + 1]
                    if open2[I, J, K] > 0.0:
                        u2[I, J, K] -= dt / rho2[I, J, K] * dp / pdist2[K]
        if err <= tol:
            return sweep + 1, err
    return max_sweeps, err


class HSMAC:
    """The paper's pressure iteration (Hirt & Cook 1972).

    ``tolerance`` as for ``MultigridPCG`` (|div u| dt per cell, [-]);
    ``relaxation`` the over-relaxation factor omega (1 < omega < 2);
    ``max_iterations`` sweeps before the step is reported as not converged.
    """

    name = "hsmac"

    def __init__(self, tolerance=1e-8, max_iterations=20000, relaxation=1.8):
        self.tolerance, self.max_iterations, self.relaxation = tolerance, max_iterations, relaxation

    def project(self, problem, state, dt, singular=False):
        """The projection phase: u = u* corrected by last step's pressure, then swept until
        div(a u) = -da/dt; returns (iterations, residual)."""
        for d in range(3):
            state.vel[d][...] = state.ustar[d]
        problem.correct(state.vel, state.rho_face, dt)          # start from last step's pressure
        return self.solve_velocity(problem, state.vel, state.rho_face, state.void_fraction_face, state.dvoid_dt, dt)

    def solve_velocity(self, problem, vel, rho_face, void_fraction_face, dvoid_dt, dt):
        """Corrects ``vel`` in place and accumulates the pressure change in ``problem.p``."""
        gr = problem.grid
        it, err = _sweeps(tuple(vel), problem.p, problem.diag, tuple(rho_face), tuple(void_fraction_face), gr.arrays(),
                          dvoid_dt, dt, self.relaxation, self.tolerance, self.max_iterations)
        return int(it), float(err)
