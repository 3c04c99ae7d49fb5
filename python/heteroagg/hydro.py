"""Stokesian dynamics: hydrodynamic interactions of equal spheres in unbounded Stokes flow.

Two-sphere resistance scalars (SPEC §2): the exact twin-multipole series of Jeffrey & Onishi (1984)
and Jeffrey (1992), evaluated in a uniformly valid form with the near-contact singularities summed
in closed form (accurate to about 1e-8 for s >= 2.05 and 2e-5 absolute down to s - 2 = 1e-4).

Many-sphere velocities (:func:`velocities`): FTS Stokesian dynamics, R = (M∞)⁻¹ + Σ pairs
(R2B,exact − R2B,∞) (Durlofsky, Brady & Bossis 1987), in simple shear u∞ = γ̇ y e_z.
"""

from __future__ import annotations

import numpy as np

from heteroagg import _core

__all__ = ["OVERLAP_TOLERANCE", "PAIR_SCALAR_NAMES", "pair_scalars", "velocities"]

#: Names of the 22 scalars returned by :func:`pair_scalars`.
PAIR_SCALAR_NAMES = (
    "X11A", "X12A", "Y11A", "Y12A", "Y11B", "Y12B", "X11C", "X12C", "Y11C", "Y12C", "X11G",
    "X12G", "Y11G", "Y12G", "Y11H", "Y12H", "X11M", "X12M", "Y11M", "Y12M", "Z11M", "Z12M",
)  # fmt: skip


def pair_scalars(s):
    """Exact resistance scalars of two equal spheres at dimensionless centre distance ``s``.

    Parameters
    ----------
    s : float or array_like
        Centre-to-centre distance divided by the sphere radius, s = r/a (dimensionless, not SI).
        Every value must be finite and > 2 (touching spheres are s = 2).

    Returns
    -------
    dict
        ``"X11A", "X12A", ..., "Z12M"`` -> float (scalar ``s``) or array of the shape of ``s``.
        The scalars are dimensionless; the dimensional resistance functions are obtained by
        multiplying the A group (X^A, Y^A) by 6πμa, the B and G groups (Y^B; X^G, Y^G) by
        4πμa², the C and H groups (X^C, Y^C; Y^H) by 8πμa³, and the M group (X^M, Y^M, Z^M)
        by (20/3)πμa³ (Jeffrey & Onishi 1984 / Kim & Karrila normalisation; '11' = self,
        '12' = pair terms, d = (x2 - x1)/r).

    Raises
    ------
    ValueError
        If any value of ``s`` is <= 2 or not finite.
    """
    arr = np.asarray(s, dtype=np.float64)
    if arr.ndim == 0:
        return _core.pair_scalars(float(arr))
    flat = np.ascontiguousarray(arr.ravel())
    out = _core.pair_scalars(flat)
    return {name: np.asarray(v).reshape(arr.shape) for name, v in out.items()}


#: Spheres may overlap by at most this fraction of the radius (centre distance >= (2 - tol) a).
OVERLAP_TOLERANCE = 0.01


def _vectors(name, value, n):
    """Validate an (n, 3) float array (None -> zeros)."""
    if value is None:
        return np.zeros((n, 3))
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (n, 3):
        raise ValueError(f"{name}: expected shape ({n}, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinity")
    return arr


def _positive(name, value):
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
    return v


def velocities(
    positions,
    forces=None,
    torques=None,
    shear_rate=0.0,
    radius=1.0,
    viscosity=1.0,
    lubrication_cutoff=None,
    stresslets=False,
    parallel=True,
):
    """Translational and angular velocities of N equal force/torque-loaded spheres in shear.

    FTS Stokesian dynamics with exact two-sphere lubrication (SPEC §2), background simple shear
    u∞ = γ̇ y e_z (vorticity along x: ω∞ = (γ̇/2) e_x; E∞ has only E_yz = E_zy = γ̇/2).
    Any consistent unit system works; in SI: positions in m, forces in N, torques in N m,
    shear rate in 1/s, radius in m, viscosity in Pa s, giving U in m/s and Ω in rad/s.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres (length). Centre distances must be >= (2 - OVERLAP_TOLERANCE) * radius.
    forces, torques : array_like, shape (N, 3), optional
        External (non-hydrodynamic) force and torque on each sphere; default zero.
    shear_rate : float
        γ̇ of u∞ = γ̇ y e_z (1/time); 0 for a quiescent fluid.
    radius, viscosity : float
        Sphere radius a (length) and fluid viscosity μ, both > 0.
    lubrication_cutoff : float, optional
        Gap δ (length) below which the pair scalars are frozen: they are evaluated at
        max(h, δ). Default 2e-4 * radius.
    stresslets : bool
        Also return the Batchelor stresslets S^H (N, 3, 3) in viscosity * radius³ * shear-rate
        units (N m in SI); an isolated free sphere has S^H = (20/3)π μ a³ E∞.
    parallel : bool
        Use all threads inside the dense algebra (False: sequential).

    Returns
    -------
    (U, Omega) or (U, Omega, S)
        (N, 3) arrays of absolute velocities (length/time) and angular velocities (1/time).

    Raises
    ------
    ValueError
        Wrong shapes, NaN/inf, non-positive radius, viscosity or cutoff, or overlapping spheres.
    """
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] < 1:
        raise ValueError(f"positions: expected shape (N, 3) with N >= 1, got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions: contains NaN or infinity")
    n = pos.shape[0]
    f = _vectors("forces", forces, n)
    t = _vectors("torques", torques, n)
    a = _positive("radius", radius)
    mu = _positive("viscosity", viscosity)
    g = float(shear_rate)
    if not np.isfinite(g):
        raise ValueError(f"shear_rate: must be finite, got {shear_rate!r}")
    delta = (
        2e-4 * a
        if lubrication_cutoff is None
        else _positive("lubrication_cutoff", lubrication_cutoff)
    )
    x = pos / a
    if n > 1:
        diff = x[:, None, :] - x[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        np.fill_diagonal(d2, np.inf)
        i, j = np.unravel_index(np.argmin(d2), d2.shape)
        smin = float(np.sqrt(d2[i, j]))
        if smin < 2.0 - OVERLAP_TOLERANCE:
            raise ValueError(
                f"positions: spheres {min(i, j)} and {max(i, j)} overlap (centre distance "
                f"{smin:.6g} radii < {2.0 - OVERLAP_TOLERANCE})"
            )
    u, w, s = _core.hydro_velocities(
        np.ascontiguousarray(x),
        np.ascontiguousarray(f / (mu * a * a)),
        np.ascontiguousarray(t / (mu * a**3)),
        g,
        delta / a,
        bool(stresslets),
        bool(parallel),
    )
    u = u * a
    if stresslets:
        return u, w, s.reshape(n, 3, 3) * (mu * a**3)
    return u, w
