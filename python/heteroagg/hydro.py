"""Stokesian dynamics: hydrodynamic interactions of equal spheres in unbounded Stokes flow.

Two-sphere resistance scalars (SPEC §2): the exact twin-multipole series of Jeffrey & Onishi (1984)
and Jeffrey (1992), evaluated in a uniformly valid form with the near-contact singularities summed
in closed form (accurate to about 1e-8 for s >= 2.05 and 2e-5 absolute down to s - 2 = 1e-4).
"""

from __future__ import annotations

import numpy as np

from heteroagg import _core

__all__ = ["PAIR_SCALAR_NAMES", "pair_scalars"]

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
