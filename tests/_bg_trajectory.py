"""Independent two-sphere trajectory analysis (SPEC §5) used as the reference of the DEM tests.

Relative position r = x_β − x_α (radii), time in strain γ̇t, simple shear u∞ = y e_z:

    dr/dt = ω∞×r + E∞·r − [A ee + B(I−ee)]·E∞·r + (G ee + H(I−ee))·F/(3πμa),

with the Batchelor–Green functions A, B, G of two equal spheres and the central pair force
F = f(h) e (f > 0 repulsive). For a central force H never enters. The colloidal force is coded
here from the SPEC §3 formulas (not taken from the package). A, B, G come from two-sphere
solves of the package's hydrodynamics (heteroagg.hydro.velocities, the fts_assembly.md §5
recipes) on a fine s-grid with the same lubrication cutoff as the DEM, checked against
relative_motion_equal.csv, and interpolated in log(s − 2). The independent parts are the force
law, the trajectory integration (scipy LSODA with event location) and the capture decision.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

EPS0 = 8.8541878188e-12  # CODATA 2022 (the package uses it; SPEC Table 1 rounds to 8.854e-12)


def pair_force_si(h, psi_i, psi_j, p):
    """SPEC §3 pair force (N, > 0 repulsive) at gap h (m): Gregory-retarded vdW, constant
    potential HHF double layer, DLVO held at h = 0 for overlap plus DMT/Hertz repulsion."""
    a, A, z0, lam = p.radius, p.hamaker, p.z0, p.retardation_wavelength
    eps = p.relative_permittivity * EPS0
    k = p.kappa
    hp = max(h, 0.0)
    q = 1.0 + 14.0 * hp / lam
    f_vdw = -(A * a / 12.0) * (q + 14.0 * (hp + z0) / lam) / ((hp + z0) ** 2 * q * q)
    f_edl = 2 * math.pi * eps * a * k * (
        psi_i * psi_j * math.exp(-k * hp) - 0.5 * (psi_i**2 + psi_j**2) * math.exp(-2 * k * hp)
    )
    f = f_vdw + f_edl
    if h < 0:
        estar = p.youngs_modulus / (2.0 * (1.0 - p.poisson_ratio**2))
        f += (4.0 / 3.0) * estar * math.sqrt(a / 2.0) * (-h) ** 1.5
    return f


def bg_functions_from_solver(s_values, delta):
    """A, B, G, H at s (radii) from two-sphere solves with lubrication cutoff delta (radii)."""
    import heteroagg as ha

    A, B, G, H = [], [], [], []
    for s in s_values:
        # A: the pair on the extensional axis e = (0, 1, 1)/√2, e·E∞·e = 1/2 (γ̇ = 1).
        e = np.array([0.0, 1.0, 1.0]) / math.sqrt(2.0)
        pos = np.array([-0.5 * s * e, 0.5 * s * e])
        U, _ = ha.hydro.velocities(pos, shear_rate=1.0, lubrication_cutoff=delta)
        A.append(1.0 - 2.0 * np.dot(U[1] - U[0], e) / s)
        # B: r = s e_y, E∞·r ⊥ r; affine relative velocity s e_z.
        pos = np.array([[0.0, -0.5 * s, 0.0], [0.0, 0.5 * s, 0.0]])
        U, _ = ha.hydro.velocities(pos, shear_rate=1.0, lubrication_cutoff=delta)
        B.append(2.0 * (s - (U[1] - U[0])[2]) / s)
        # G, H: +F̂ on 2, −F̂ on 1, no flow; 3πμa (U2 − U1)·F̂.
        pos = np.array([[-0.5 * s, 0.0, 0.0], [0.5 * s, 0.0, 0.0]])
        F = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
        U, _ = ha.hydro.velocities(pos, forces=F, lubrication_cutoff=delta)
        G.append(3.0 * math.pi * (U[1] - U[0])[0])
        F = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
        U, _ = ha.hydro.velocities(pos, forces=F, lubrication_cutoff=delta)
        H.append(3.0 * math.pi * (U[1] - U[0])[1])
    return np.array(A), np.array(B), np.array(G), np.array(H)


@functools.lru_cache(maxsize=8)
def bg_splines(delta: float, s_max: float = 13.0, n: int = 160):
    """Splines of A, B, log G in log(s − 2) on (delta, s_max − 2); frozen below delta."""
    xi = np.geomspace(delta, s_max - 2.0, n)
    A, B, G, _ = bg_functions_from_solver(2.0 + xi, delta)
    lx = np.log(xi)
    return CubicSpline(lx, A), CubicSpline(lx, B), CubicSpline(lx, np.log(G)), delta, s_max


def _abg(s, spl):
    sa, sb, sg, delta, s_max = spl
    if s >= s_max:  # far-field asymptotes (Batchelor & Green 1972)
        return 5.0 / s**3 - 8.0 / s**5, 16.0 / (3.0 * s**5), 1.0 - 3.0 / (2 * s) + 1.0 / s**3
    lx = math.log(max(s - 2.0, delta))
    return float(sa(lx)), float(sb(lx)), math.exp(float(sg(lx)))


def trajectory(x, y, psi_alpha, psi_beta, params, z0=-10.0, max_strain=500.0, rtol=1e-9):
    """Integrate one relative trajectory from (x, y, z0) (radii). Returns (outcome, strain, sol).

    outcome: "aggregated" at the first h <= 0, "missed" when r_z reaches −z0, "timeout" at
    max_strain."""
    delta = params.lubrication_cutoff / params.radius
    spl = bg_splines(delta)
    fu = params.viscosity * params.radius**2 * params.shear_rate  # force unit μ a² γ̇
    a = params.radius
    cut = 1e-9 * abs(pair_force_si(0.0, psi_alpha, psi_beta, params))

    def rhs(t, r):
        s = math.sqrt(r @ r)
        e = r / s
        Er = np.array([0.0, 0.5 * r[2], 0.5 * r[1]])
        wr = np.array([0.0, -0.5 * r[2], 0.5 * r[1]])  # ω∞ × r with ω∞ = ½ e_x
        A, B, G = _abg(s, spl)
        eEr = e @ Er
        v = wr + Er - (A * eEr * e + B * (Er - eEr * e))
        f = pair_force_si((s - 2.0) * a, psi_alpha, psi_beta, params)
        if abs(f) > cut:
            v = v + G * (f / fu) * e / (3.0 * math.pi)
        return v

    def contact(t, r):
        return math.sqrt(r @ r) - 2.0

    contact.terminal = True
    contact.direction = -1

    def passed(t, r):
        return r[2] + z0

    passed.terminal = True
    passed.direction = 1
    sol = solve_ivp(rhs, (0.0, max_strain), np.array([x, y, z0], dtype=float), method="LSODA",
                    rtol=rtol,
                    atol=1e-12, events=(contact, passed))
    if sol.t_events[0].size:
        return "aggregated", float(sol.t_events[0][0]), sol
    if sol.t_events[1].size:
        return "missed", float(sol.t_events[1][0]), sol
    return "timeout", float(sol.t[-1]), sol


def boundary_y(x, psi_alpha, psi_beta, params, y_lo, y_hi, tol=1e-3):
    """Bisect the capture boundary along y at fixed x between a captured y_lo and a missed
    y_hi (radii)."""
    c_lo = trajectory(x, y_lo, psi_alpha, psi_beta, params)[0] == "aggregated"
    c_hi = trajectory(x, y_hi, psi_alpha, psi_beta, params)[0] == "aggregated"
    assert c_lo != c_hi, "bracket does not straddle the boundary"
    while y_hi - y_lo > tol:
        ym = 0.5 * (y_lo + y_hi)
        cm = trajectory(x, ym, psi_alpha, psi_beta, params)[0] == "aggregated"
        if cm == c_lo:
            y_lo = ym
        else:
            y_hi = ym
    return 0.5 * (y_lo + y_hi)
