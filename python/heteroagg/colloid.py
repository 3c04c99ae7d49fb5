"""Colloidal pair interaction between two equal spheres (SPEC §3), SI units.

h is the surface-to-surface gap (m); F > 0 is repulsive and F = −dV/dh everywhere:

* van der Waals with Gregory (1981) retardation: V = −A_H a f(h) / (12 (h + z0)),
  f(h) = 1 / (1 + 14 h / λ);
* constant-potential double layer (HHF 1966, expanded):
  V = 2π ε_r ε_0 a [Ψ_i Ψ_j e^{−κh} − ¼ (Ψ_i² + Ψ_j²) e^{−2κh}];
* contact (h < 0, DMT form): DLVO held at its h = 0 value plus the Hertz repulsion
  F = (4/3) E* √R* (−h)^{3/2}, E* = E / (2 (1 − ν²)), R* = a/2.

The evaluation is done by the Rust engine (`heteroagg._core`); these wrappers broadcast numpy
inputs and validate them.
"""

from __future__ import annotations

import numpy as np

from heteroagg import _core
from heteroagg.config import PhysicalParams


def _params(params: PhysicalParams | None) -> PhysicalParams:
    if params is None:
        return PhysicalParams()
    if not isinstance(params, PhysicalParams):
        raise ValueError(f"params: expected PhysicalParams or None, got {type(params).__name__}")
    return params


def _as_float_array(name: str, x) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be real numbers, got {x!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite (no NaN or inf)")
    return arr


def _broadcast(h, psi_i, psi_j) -> tuple[tuple[int, ...], np.ndarray, np.ndarray, np.ndarray]:
    arrays = [
        _as_float_array("h", h),
        _as_float_array("psi_i", psi_i),
        _as_float_array("psi_j", psi_j),
    ]
    try:
        b = np.broadcast_arrays(*arrays)
    except ValueError:
        shapes = ", ".join(str(a.shape) for a in arrays)
        raise ValueError(f"h, psi_i, psi_j: shapes {shapes} do not broadcast") from None
    shape = b[0].shape
    flat = [np.ascontiguousarray(a.ravel()) for a in b]
    return shape, flat[0], flat[1], flat[2]


def _shaped(values: np.ndarray, shape: tuple[int, ...]):
    out = values.reshape(shape)
    return float(out) if shape == () else out


def potential(h, psi_i, psi_j, params: PhysicalParams | None = None):
    """Pair potential V (J) at gap ``h`` (m) for surface potentials ``psi_i``, ``psi_j`` (V).

    Inputs broadcast against each other (numpy rules); scalars give a float. ``params``
    defaults to ``PhysicalParams()`` (paper Table 1). Includes the contact branch for h < 0, so
    that ``force = −dV/dh`` everywhere (SPEC §3).
    """
    p = _params(params)
    shape, hh, a, b = _broadcast(h, psi_i, psi_j)
    v = _core.colloid_pair_potential(hh, a, b, p.colloid_dict())
    return _shaped(np.asarray(v), shape)


def force(h, psi_i, psi_j, params: PhysicalParams | None = None):
    """Normal pair force F (N, > 0 repulsive) at gap ``h`` (m), potentials ``psi_i``, ``psi_j`` (V).

    DLVO (SPEC §3.1–3.2) for h ≥ 0; for h < 0 DLVO is held at its h = 0 value and the Hertz
    repulsion (4/3) E* √(a/2) (−h)^{3/2} is added (SPEC §3.3). Broadcasting as in `potential`.
    """
    p = _params(params)
    shape, hh, a, b = _broadcast(h, psi_i, psi_j)
    f, _ = _core.colloid_pair_force(hh, a, b, p.colloid_dict())
    return _shaped(np.asarray(f), shape)


def force_derivative(h, psi_i, psi_j, params: PhysicalParams | None = None):
    """Analytic dF/dh (N/m) of `force` at gap ``h`` (m); for h < 0 the Hertz slope only.

    This is the pair stiffness the stiff encounter integrator uses. Broadcasting as in
    `potential`.
    """
    p = _params(params)
    shape, hh, a, b = _broadcast(h, psi_i, psi_j)
    _, df = _core.colloid_pair_force(hh, a, b, p.colloid_dict())
    return _shaped(np.asarray(df), shape)


def interaction_range(
    psi_i: float, psi_j: float, params: PhysicalParams | None = None, rel: float = 1e-8
) -> float:
    """Gap (m) beyond which |F(h)| < ``rel`` · |F(0)| (SPEC §3.4), for potentials in V.

    ``rel`` must lie in (0, 1). Where |F(0)| vanishes (no vdW, equal potentials) the peak
    double-layer force is the reference instead. Forces beyond this gap may be dropped.
    """
    p = _params(params)
    vals = {}
    for name, x in (("psi_i", psi_i), ("psi_j", psi_j), ("rel", rel)):
        arr = _as_float_array(name, x)
        if arr.shape != ():
            raise ValueError(f"{name}: must be a scalar")
        vals[name] = float(arr)
    return _core.colloid_interaction_range(
        vals["psi_i"], vals["psi_j"], vals["rel"], p.colloid_dict()
    )


__all__ = ["force", "force_derivative", "interaction_range", "potential"]
