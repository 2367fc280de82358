"""Plain NumPy reference of the contact forces, written from the equations
(SPEC §1, Cundall & Strack 1979) independently of the Numba kernels."""
import numpy as np


def linear_law(p, delta, vn, r_eff, m_eff):
    fn = np.maximum(0.0, p.k_n * delta + p.c_n * vn)
    return fn, np.full_like(fn, p.k_s), np.full_like(fn, p.c_s), p.friction


def hertz_law(p, delta, vn, r_eff, m_eff):
    root = np.sqrt(r_eff * delta)
    sn, st = 2 * p.y_star * root, 8 * p.g_star * root
    fn = np.maximum(0.0, 2.0 / 3.0 * sn * delta + p.damping * np.sqrt(sn * m_eff) * vn)
    return fn, st, p.damping * np.sqrt(st * m_eff), p.friction


def contact_batch(law, params, dt, n, delta, ri, rj, m_eff, r_eff, v, wi, wj, xi):
    """Vectorised over contacts: force on i, torque on i, new history."""
    s = ri[:, None] * wi + rj[:, None] * wj
    vc = v + np.cross(s, n)
    vn = np.einsum("ij,ij->i", vc, n)
    vt = vc - vn[:, None] * n
    fn, kt, ct, mu = law(params, delta, vn, r_eff, m_eff)
    xi = xi - np.einsum("ij,ij->i", xi, n)[:, None] * n
    xi = xi + vt * dt
    ft = -kt[:, None] * xi - ct[:, None] * vt
    mag = np.linalg.norm(ft, axis=1)
    slide = mag > mu * fn
    scale = np.where(slide, mu * fn / np.where(mag > 0, mag, 1.0), 1.0)
    ft = ft * scale[:, None]
    xi = np.where(slide[:, None], -ft / kt[:, None], xi)
    force = -fn[:, None] * n + ft
    torque = ri[:, None] * np.cross(n, ft)
    return force, torque, xi


def closest_point(kind, point, normal, verts, x):
    """Closest point of one wall to x (plane: signed distance)."""
    if kind == 0:
        dist = (x - point) @ normal
        return -normal, dist
    if kind == 1:
        a, b = verts[0], verts[1]
        t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        c = a + t * (b - a)
    else:
        h = (x - verts[0]) @ normal
        q = x - h * normal
        m = len(verts)
        inside = all(np.cross(verts[(e + 1) % m] - verts[e], q - verts[e]) @ normal >= 0 for e in range(m))
        if inside:
            c = q
        else:
            best = None
            for e in range(m):
                a, b = verts[e], verts[(e + 1) % m]
                t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
                cc = a + t * (b - a)
                if best is None or (cc - x) @ (cc - x) < best[0]:
                    best = ((cc - x) @ (cc - x), cc)
            c = best[1]
    d = c - x
    dist = np.linalg.norm(d)
    return d / dist, dist
