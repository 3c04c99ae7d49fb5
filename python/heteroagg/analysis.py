"""Cluster structure analysis (SPEC §7; paper "Cluster Characterization", Figs 7–10).

Units: every function here is unit-agnostic. ``positions`` (N, 3) are particle centres and
``radius`` is the primary-particle radius a *in the same unit* (SI metres, or radii with
``radius=1``); lengths come back in that unit, angles in degrees.

Types are integer codes: 0 = A (majority), 1 = B (minority). Two particles are in contact when
their gap h = |r_ij| − 2a ≤ ``contact_gap`` (SPEC §4; the simulation uses ``contact_gap=0``, and
its bonded pairs overlap slightly). Clusters built by hand at exactly 2a may, through rounding,
sit a hair above contact: pass a tiny positive ``contact_gap`` (e.g. 1e-9 a) for those.

The heavy lifting is done in Rust (``heteroagg._core``); the dart method runs its orientations in
parallel with one random stream per orientation, so results do not depend on the thread count.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import polars as pl

from heteroagg import _core
from heteroagg.config import _real

__all__ = [
    "ClusterStructure",
    "PlateauProjection",
    "EngineCost",
    "earliest_plateau",
    "engine_cost",
    "engine_seconds",
    "PlateauEta",
    "plateau_eta",
    "capture_fraction",
    "capture_by_surface",
    "AggregationBudget",
    "aggregation_budget",
    "FractalFit",
    "fractal_dimension",
    "last_appearances",
    "growth_rate",
    "plateau_onset",
    "plateau_reached",
    "SurfaceCounts",
    "analyse_clusters",
    "coordination_numbers",
    "gyration_tensor",
    "minority_coordination",
    "outer_radius",
    "principal_radii",
    "radius_of_gyration",
    "random_rotations",
    "relative_growth_rate",
    "shape_anisotropy",
    "surface_composition",
    "surface_counts",
    "three_particle_angles",
]

SURFACE_METHODS = ("paper", "accessible")


# ----------------------------------------------------------------------------------- validation
def _positions(positions, name: str = "positions", allow_empty: bool = True) -> np.ndarray:
    try:
        pos = np.ascontiguousarray(positions, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not convertible to a float array ({exc})") from None
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (N, 3), got {pos.shape}")
    if not allow_empty and pos.shape[0] == 0:
        raise ValueError(f"{name}: cluster is empty")
    if not np.all(np.isfinite(pos)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return pos


def _types(types, n: int, name: str = "types") -> np.ndarray:
    t = np.asarray(types)
    if t.ndim != 1 or t.shape[0] != n:
        raise ValueError(f"{name}: expected shape ({n},), got {t.shape}")
    if t.dtype.kind == "b":
        t = t.astype(np.int64)
    elif t.dtype.kind == "f":
        if not np.all(np.isfinite(t)) or np.any(t != np.round(t)):
            raise ValueError(f"{name}: values must be the integer codes 0 (A) or 1 (B)")
    elif t.dtype.kind not in "iu":
        raise ValueError(f"{name}: expected integer codes 0 (A) or 1 (B), got dtype {t.dtype}")
    t = t.astype(np.int64)
    bad = ~np.isin(t, (0, 1))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: entry {i} is {t[i]}, expected 0 (A) or 1 (B)")
    return np.ascontiguousarray(t)


def _positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
    return v


def _gap(contact_gap, radius: float) -> float:
    try:
        g = float(contact_gap)
    except (TypeError, ValueError):
        raise ValueError(f"contact_gap: must be a number, got {contact_gap!r}") from None
    if not np.isfinite(g) or g <= -2.0 * radius:
        raise ValueError(f"contact_gap: must be finite and > -2*radius, got {contact_gap!r}")
    return g


def _count(value, name: str, upper: int = 2**63 - 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: must be an integer, got {value!r}")
    if not 1 <= int(value) <= upper:
        raise ValueError(f"{name}: must be in 1..{upper}, got {value}")
    return int(value)


def _seed(seed) -> int:
    if (
        isinstance(seed, bool)
        or not isinstance(seed, (int, np.integer))
        or not (0 <= int(seed) < 2**64)
    ):
        raise ValueError(f"seed: must be an integer in [0, 2**64), got {seed!r}")
    return int(seed)


def _method(method) -> str:
    if method not in SURFACE_METHODS:
        raise ValueError(f"method: expected one of {SURFACE_METHODS}, got {method!r}")
    return method


def _type_code(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value not in (0, 1):
        raise ValueError(f"{name}: must be 0 (A) or 1 (B), got {value!r}")
    return int(value)


def _cluster(positions, types, radius, allow_empty: bool = True):
    pos = _positions(positions, allow_empty=allow_empty)
    return pos, _types(types, pos.shape[0]), _positive(radius, "radius")


# ------------------------------------------------------------------------------ single cluster
def coordination_numbers(positions, types, radius, contact_gap: float = 0.0) -> np.ndarray:
    """Number of contacts of every particle (gap h = |r| − 2a ≤ ``contact_gap``), int64 (N,).

    Cell-list search, O(N). ``radius`` and ``contact_gap`` in the unit of ``positions``.
    """
    pos, t, a = _cluster(positions, types, radius)
    g = _gap(contact_gap, a)
    return np.asarray(_core.analysis_coordination_numbers(pos, t, a, g), dtype=np.int64)


def minority_coordination(positions, types, radius, contact_gap: float = 0.0) -> float:
    """Mean coordination number of the B (minority, type 1) particles, counting contacts with
    either type (paper Fig 9); NaN if the cluster has no B."""
    nc = coordination_numbers(positions, types, radius, contact_gap)
    t = _types(types, nc.shape[0])
    return float(nc[t == 1].mean()) if np.any(t == 1) else float("nan")


def three_particle_angles(
    positions, types, radius, center: int = 1, ends: int = 0, contact_gap: float = 0.0
) -> np.ndarray:
    """Three-particle angles in degrees (SPEC §7, paper eq 13).

    For every particle of type ``center`` and every unordered pair of its contacting neighbours of
    type ``ends``: θ = 2 arcsin(d / (4a)), d the distance between the two end particles (the
    arcsin argument is clamped to [−1, 1]). Defaults give the paper's θ_ABA (B centre, A ends).
    """
    pos, t, a = _cluster(positions, types, radius)
    c, e = _type_code(center, "center"), _type_code(ends, "ends")
    g = _gap(contact_gap, a)
    return np.asarray(_core.analysis_three_particle_angles(pos, t, a, c, e, g))


class SurfaceCounts(NamedTuple):
    """Per-view dart counts of :func:`surface_counts` (arrays of length = number of views)."""

    hits_a: np.ndarray
    hits_b: np.ndarray
    darts: np.ndarray
    half_side: np.ndarray  # R, half side of the dart square, unit of the positions

    @property
    def phi_a(self) -> np.ndarray:
        """φ_A of each view (NaN for a view without hits)."""
        hits = self.hits_a + self.hits_b
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(hits > 0, self.hits_a / np.maximum(hits, 1), np.nan)


def random_rotations(count: int, seed: int = 0) -> np.ndarray:
    """The ``count`` random view matrices (uniform on SO(3)) that :func:`surface_counts` and
    :func:`surface_composition` use with this ``seed``, shape (count, 3, 3); rows x', y', view
    axis z'. Passing them as ``rotations=`` reproduces the same per-view counts."""
    return np.asarray(
        _core.analysis_random_rotations(_count(count, "count", 2**32 - 1), _seed(seed))
    )


def surface_counts(
    positions,
    types,
    radius,
    method: str = "paper",
    orientations: int = 100,
    darts: int = 100_000,
    seed: int = 0,
    rotations=None,
) -> SurfaceCounts:
    """Dart counts per view (see :func:`surface_composition`).

    ``rotations`` (K, 3, 3), optional: explicit orthonormal view matrices (rows x', y', view axis
    z'; the viewer sits at +z') instead of ``orientations`` random ones (by default view k uses
    ``random_rotations(orientations, seed)[k]``). View k draws its darts from random stream k.
    """
    pos, t, a = _cluster(positions, types, radius, allow_empty=False)
    m = _method(method)
    d = _count(darts, "darts")
    s = _seed(seed)
    if rotations is None:
        k = _count(orientations, "orientations", 2**32 - 1)
        out = _core.analysis_surface_counts(pos, t, a, m, k, d, s, None)
    else:
        rot = np.ascontiguousarray(rotations, dtype=np.float64)
        if rot.ndim == 2:
            rot = rot[None]
        if rot.ndim != 3 or rot.shape[1:] != (3, 3) or rot.shape[0] == 0:
            raise ValueError(f"rotations: expected shape (K, 3, 3), got {rot.shape}")
        if not np.all(np.isfinite(rot)):
            raise ValueError("rotations: contains NaN or infinite values")
        out = _core.analysis_surface_counts(pos, t, a, m, rot.shape[0], d, s, rot)
    return SurfaceCounts(*(np.asarray(x) for x in out))


def surface_composition(
    positions,
    types,
    radius,
    method: str = "paper",
    orientations: int = 100,
    darts: int = 100_000,
    seed: int = 0,
) -> float:
    """Surface composition φ_A by the dart method (SPEC §7), averaged over random orientations.

    Each view: rotate the cluster by an orientation uniform on SO(3), project along the view axis,
    throw ``darts`` darts uniformly in [−R, R]² around the projected centre of mass, R = (largest
    projected centre distance) + r_hit, which encloses the projection. Per view
    φ_A,k = darts on A / darts on the cluster; the result is the mean of φ_A,k over views
    (ratios averaged, as the paper averages over orientations).

    - ``method="paper"``: r_hit = a; a dart belongs to the front-most surface it lands on.
    - ``method="accessible"``: a probe sphere of radius a, centred on the dart's line, is lowered
      along the view axis and stops at the first particle it touches (r_hit = 2a); surface buried
      in crevices no other particle can reach is never counted (the flaw the paper notes).

    Paper settings: 100 orientations × 10⁵ darts. Statistical error per view ≈
    sqrt(φ(1−φ)/hits); see :func:`surface_counts` for the per-view numbers.
    """
    pos, t, a = _cluster(positions, types, radius, allow_empty=False)
    return float(
        _core.analysis_surface_composition(
            pos,
            t,
            a,
            _method(method),
            _count(orientations, "orientations", 2**32 - 1),
            _count(darts, "darts"),
            _seed(seed),
        )
    )


def outer_radius(positions, radius) -> float:
    """Outer radius R_outer = max_p |x_p − x_cm| + a (unit of the positions)."""
    pos = _positions(positions, allow_empty=False)
    return float(_core.analysis_outer_radius(pos, _positive(radius, "radius")))


def radius_of_gyration(positions, radius=1.0, include_sphere_inertia: bool = False) -> float:
    """Radius of gyration of the particle centres, sqrt(mean |x_p − x_cm|²).

    With ``include_sphere_inertia=True`` each sphere's own (3/5)a² is added under the root
    (solid spheres; a lone sphere then has R_g = sqrt(3/5) a instead of 0). ``radius`` only
    matters then.
    """
    pos = _positions(positions, allow_empty=False)
    a = _positive(radius, "radius")
    return float(_core.analysis_radius_of_gyration(pos, a, bool(include_sphere_inertia)))


def _gyration(positions, radius, include_sphere_inertia):
    pos = _positions(positions, allow_empty=False)
    a = _positive(radius, "radius")
    return _core.analysis_gyration(pos, a, bool(include_sphere_inertia))


def gyration_tensor(positions, radius=1.0, include_sphere_inertia: bool = False) -> np.ndarray:
    """Gyration tensor S = mean_p (x_p − x_cm)(x_p − x_cm)ᵀ of the centres, shape (3, 3), in the
    unit of the positions squared; its trace is R_g². With ``include_sphere_inertia=True`` each
    solid sphere's own (1/5)a² is added on the diagonal (trace then matches
    :func:`radius_of_gyration` with the same flag).
    """
    return np.asarray(_gyration(positions, radius, include_sphere_inertia)[0])


def principal_radii(positions, radius=1.0, include_sphere_inertia: bool = False) -> np.ndarray:
    """Principal radii of gyration R_1 ≤ R_2 ≤ R_3, the square roots of the eigenvalues of
    :func:`gyration_tensor`; R_1² + R_2² + R_3² = R_g². A straight chain of N centres spaced d
    has (0, 0, d √((N² − 1)/12)).
    """
    return np.asarray(_gyration(positions, radius, include_sphere_inertia)[1])


def shape_anisotropy(positions, radius=1.0, include_sphere_inertia: bool = False) -> float:
    """Relative shape anisotropy κ² = 1 − 3(λ1λ2 + λ2λ3 + λ3λ1)/(λ1 + λ2 + λ3)² of the
    gyration tensor, λ its eigenvalues (Theodorou & Suter, Macromolecules 18, 1206 (1985)).

    0 for equal principal moments (regular octahedron, isotropic cloud), 1/4 for a regular
    planar polygon, 1 for a straight chain. NaN for a lone sphere unless
    ``include_sphere_inertia=True``.
    """
    return float(_gyration(positions, radius, include_sphere_inertia)[2])


# ------------------------------------------------------------------------------ many clusters
PARTICLE_COLUMNS = ("snapshot", "aggregate", "type", "x", "y", "z")

_RESULT_SCHEMA = {
    "snapshot": pl.Int64,
    "aggregate": pl.Int64,
    "P": pl.Int64,
    "n_A": pl.Int64,
    "n_B": pl.Int64,
    "R_outer": pl.Float64,
    "R_g": pl.Float64,
    "R_g1": pl.Float64,
    "R_g2": pl.Float64,
    "R_g3": pl.Float64,
    "anisotropy": pl.Float64,
    "n_c_minority_mean": pl.Float64,
    "theta_mean": pl.Float64,
    "theta_std": pl.Float64,
    "n_theta": pl.Int64,
    "phi_a": pl.Float64,
    "phi_a_accessible": pl.Float64,
}


def analyse_clusters(
    particles: pl.DataFrame,
    radius,
    *,
    contact_gap: float = 0.0,
    methods: Sequence[str] = ("paper",),
    orientations: int = 100,
    darts: int = 100_000,
    seed: int = 0,
    min_size: int = 2,
    include_sphere_inertia: bool = False,
) -> pl.DataFrame:
    """Structure of every aggregate in a particles table (SPEC §7 "per aggregate").

    ``particles`` has columns (snapshot, aggregate, type, x, y, z): one row per primary particle,
    as in a simulation's ``result.particles`` (where the aggregate column is called ``id``),
    ``type`` 0/1 (or "A"/"B"), positions in the unit of ``radius``. Aggregates with fewer than
    ``min_size`` particles are skipped (SPEC: P ≥ 2). Returns one row per (snapshot, aggregate),
    sorted by them, with P, n_A, n_B, R_outer, R_g, R_g1 ≤ R_g2 ≤ R_g3 (principal radii of
    gyration, :func:`principal_radii`), anisotropy (κ², :func:`shape_anisotropy`),
    n_c_minority_mean (mean contacts per B),
    theta_mean / theta_std (θ_ABA in degrees, population std), n_theta (number of ABA triples),
    phi_a (paper's dart method) and phi_a_accessible (probe method), each φ only if named in
    ``methods``. Undefined values (no B, no ABA triple, φ not requested, no dart hit the
    cluster in any view) are null.

    Clusters run in parallel; the cluster of result row c uses the random streams (c << 32) | k
    (k the view), so the table is reproducible and independent of the thread count, and row 0
    matches :func:`surface_composition` with the same seed.
    """
    if not isinstance(particles, pl.DataFrame):
        raise ValueError(f"particles: expected a polars DataFrame, got {type(particles).__name__}")
    if "aggregate" not in particles.columns and "id" in particles.columns:
        # A simulation's particles table (SimulationResult.particles) names the aggregate "id".
        particles = particles.rename({"id": "aggregate"})
    missing = [c for c in PARTICLE_COLUMNS if c not in particles.columns]
    if missing:
        raise ValueError(f"particles: missing columns {missing}")
    a = _positive(radius, "radius")
    g = _gap(contact_gap, a)
    if isinstance(methods, str):
        methods = (methods,)
    for m in methods:
        _method(m)
    k = _count(orientations, "orientations", 2**32 - 1)
    d = _count(darts, "darts")
    s = _seed(seed)
    mn = _count(min_size, "min_size")

    df = particles.select(PARTICLE_COLUMNS)
    if df.schema["type"] in (pl.String, pl.Categorical, pl.Enum):
        codes = {"A": 0, "B": 1}
        bad = df.filter(~pl.col("type").cast(pl.String).is_in(list(codes)))
        if bad.height:
            raise ValueError(f"particles: type {bad['type'][0]!r} is not 'A' or 'B'")
        df = df.with_columns(
            pl.col("type").cast(pl.String).replace_strict(codes, return_dtype=pl.Int64)
        )
    for c in ("snapshot", "aggregate"):
        if df[c].null_count() or not df.schema[c].is_integer():
            raise ValueError(f"particles: column {c!r} must be integers without nulls")
    df = df.with_row_index("_row").sort(["snapshot", "aggregate", "_row"])
    sizes = df.group_by(["snapshot", "aggregate"], maintain_order=True).len()
    keep = sizes.filter(pl.col("len") >= mn)
    df = df.join(keep.select("snapshot", "aggregate"), on=["snapshot", "aggregate"], how="semi")
    df = df.sort(["snapshot", "aggregate", "_row"])
    if keep.height == 0:
        return pl.DataFrame(schema=_RESULT_SCHEMA)

    pos = _positions(df.select("x", "y", "z").to_numpy(), name="particles (x, y, z)")
    t = _types(df["type"].to_numpy(), pos.shape[0], name="particles (type)")
    offsets = np.zeros(keep.height + 1, dtype=np.int64)
    offsets[1:] = np.cumsum(keep["len"].to_numpy())
    cols = _core.analysis_analyse_clusters(
        pos,
        t,
        offsets,
        a,
        g,
        "paper" in methods,
        "accessible" in methods,
        k,
        d,
        s,
        bool(include_sphere_inertia),
    )
    out = {
        "snapshot": keep["snapshot"].cast(pl.Int64),
        "aggregate": keep["aggregate"].cast(pl.Int64),
    }
    for name, dtype in _RESULT_SCHEMA.items():
        if name in out:
            continue
        series = pl.Series(name, np.asarray(cols[name]))
        out[name] = (
            series.cast(pl.Int64) if dtype == pl.Int64 else series.fill_nan(None).cast(dtype)
        )
    return pl.DataFrame(out)


# ------------------------------------------------------------------------------ compute object
@dataclass
class ClusterStructure:
    """Compute object for one cluster: ``ClusterStructure(radius).compute(positions, types)``.

    After :meth:`compute`, the attributes hold the results (unit of the positions, degrees):
    ``coordination``, ``minority_coordination``, ``angles`` (θ_ABA), ``phi_a``,
    ``phi_a_accessible``, ``outer_radius``, ``radius_of_gyration``, ``principal_radii``
    (R_1 ≤ R_2 ≤ R_3) and ``anisotropy`` (κ²).
    """

    radius: float
    contact_gap: float = 0.0
    orientations: int = 100
    darts: int = 100_000
    seed: int = 0

    def compute(self, positions, types) -> ClusterStructure:
        pos, t, a = _cluster(positions, types, self.radius, allow_empty=False)
        self.positions, self.types = pos, t
        self.coordination = coordination_numbers(pos, t, a, self.contact_gap)
        self.minority_coordination = (
            float(self.coordination[t == 1].mean()) if np.any(t == 1) else float("nan")
        )
        self.angles = three_particle_angles(pos, t, a, 1, 0, self.contact_gap)
        kw = dict(orientations=self.orientations, darts=self.darts, seed=self.seed)
        self.phi_a = surface_composition(pos, t, a, "paper", **kw)
        self.phi_a_accessible = surface_composition(pos, t, a, "accessible", **kw)
        self.outer_radius = outer_radius(pos, a)
        self.radius_of_gyration = radius_of_gyration(pos, a)
        self.principal_radii = principal_radii(pos, a)
        self.anisotropy = shape_anisotropy(pos, a)
        return self

    def plot(self, kind: str = "3d", ax=None):
        """Draw the computed cluster: ``kind="3d"`` spheres or ``"projection"`` (berry picture)."""
        from heteroagg import plots_structure

        if not hasattr(self, "positions"):
            raise ValueError("kind: call compute() before plot()")
        if kind == "3d":
            return plots_structure.plot_cluster_3d(self.positions, self.types, self.radius, ax=ax)
        if kind == "projection":
            return plots_structure.plot_cluster_projection(
                self.positions, self.types, self.radius, ax=ax, phi_a=self.phi_a
            )
        raise ValueError(f"kind: expected '3d' or 'projection', got {kind!r}")


# ------------------------------------------------------------------------------ growth kinetics
def default_window(strain) -> float:
    """The default growth-rate window: a tenth of the strain span of the samples."""
    s = np.asarray(strain, dtype=float)
    return float(s[-1] - s[0]) / 10.0


def _series(timeseries, column: str) -> tuple[np.ndarray, np.ndarray]:
    """The strain and ``column`` arrays of a timeseries, validated."""
    s = np.asarray(timeseries["strain"], dtype=float)
    p = np.asarray(timeseries[column], dtype=float)
    if s.ndim != 1 or s.shape != p.shape or s.size < 3:
        raise ValueError("timeseries: needs at least 3 samples of strain and " + column)
    if np.any(np.diff(s) < 0) or not np.all(np.isfinite(s)) or not np.all(np.isfinite(p)):
        raise ValueError("timeseries: strain must be finite and non-decreasing, values finite")
    return s, p


def _window(window: float | None, s: np.ndarray) -> float:
    """The growth-rate window: ``window``, or :func:`default_window` of the strains."""
    w = default_window(s) if window is None else float(window)
    if not (w > 0 and np.isfinite(w)):
        raise ValueError(f"window: must be finite and > 0, got {window!r}")
    return w


def _plateau_args(fraction: float, hold: float) -> float:
    """Validate the plateau test's ``fraction``; return ``hold`` as a float."""
    if not (0.0 < fraction < 1.0):
        raise ValueError(f"fraction: must be in (0, 1), got {fraction!r}")
    return _real("hold", hold, 0.0, lo_open=False)


def growth_rate(timeseries, window: float | None = None, column: str = "mean_size"):
    """Running growth rate d⟨P⟩/d(γ̇t) of a timeseries (Fig. 5): least-squares slope of
    ``column`` against ``strain`` over the samples in [s − window/2, s + window/2] around each
    sample s (window in strain units; default a tenth of the strain span).

    Returns ``(strain, slope)`` arrays; samples whose window holds fewer than 3 points get NaN.
    """
    s, p = _series(timeseries, column)
    w = _window(window, s)
    lo = np.searchsorted(s, s - w / 2, side="left")
    hi = np.searchsorted(s, s + w / 2, side="right")
    c = lambda v: np.concatenate(([0.0], np.cumsum(v)))  # noqa: E731
    x0 = s - s[0]  # centred abscissa: less cancellation in the sums
    sx, sy, sxx, sxy = c(x0), c(p), c(x0 * x0), c(x0 * p)
    n = (hi - lo).astype(float)
    Sx, Sy = sx[hi] - sx[lo], sy[hi] - sy[lo]
    Sxx, Sxy = sxx[hi] - sxx[lo], sxy[hi] - sxy[lo]
    den = n * Sxx - Sx * Sx
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = np.where((n >= 3) & (den > 0), (n * Sxy - Sx * Sy) / den, np.nan)
    return s, slope


def relative_growth_rate(timeseries, window: float | None = None,
                         column: str = "mean_size") -> tuple[np.ndarray, np.ndarray]:
    """The growth rate of :func:`growth_rate` over the full windows only (those that reach
    past neither end of the run), divided by its maximum: (window centres γ̇t, rate / peak).
    Empty arrays if no full window exists or ⟨P⟩ never grows. The last value says how close
    a run is to its plateau."""
    s, rate, peak = _full_window_rates(timeseries, window, column)
    if peak is None:
        return np.array([]), np.array([])
    return s, rate / peak


def _full_window_rates(timeseries, window: float | None, column: str = "mean_size"):
    """The growth rates of :func:`growth_rate` over the full windows (centres, rates) and
    their peak, or None as the peak if there is no full window with growth."""
    s, slope = growth_rate(timeseries, window, column)
    w = _window(window, s)
    inside = (s - w / 2 >= s[0]) & (s + w / 2 <= s[-1]) & np.isfinite(slope)
    if not np.any(inside) or float(np.max(slope[inside])) <= 0:
        return s[inside], slope[inside], None
    return s[inside], slope[inside], float(np.max(slope[inside]))


def plateau_onset(timeseries, fraction: float = 0.1, window: float | None = None,
                  column: str = "mean_size", hold: float = 0.0) -> float | None:
    """Strain γ̇t from which ⟨P⟩ has levelled off (the size stabilisation of Fig. 5): the first
    sample after which the running growth rate (:func:`growth_rate`, same ``window``) stays at
    or below ``fraction`` of its maximum for the rest of the run. Windows that reach past either
    end of the run are not used. None if the rate is still above that level at the end.

    ``hold`` (strain, default 0): report the onset only if the run goes on at least this far
    past it, so that a low rate in the last few windows alone does not count as a plateau.

    For ⟨P⟩ = 1 + A(1 − e^(−s/τ)) the onset is τ ln(1/fraction) + window/2: the peak rate is
    that of the first full window, centred at window/2 (tested).
    """
    hold = _plateau_args(fraction, hold)
    si, rel = relative_growth_rate(timeseries, window, column)
    end = float(np.asarray(timeseries["strain"], dtype=float)[-1])
    return _onset(si, rel, fraction, end, hold)


def _onset(si: np.ndarray, rel: np.ndarray, fraction: float, end: float,
           hold: float) -> float | None:
    """:func:`plateau_onset` from the output of :func:`relative_growth_rate` and the run's last
    strain ``end``."""
    if si.size == 0:
        return None
    last = int(np.nonzero(rel > fraction)[0][-1])  # the peak itself is above
    if last == si.size - 1:
        return None
    onset = float(si[last + 1])
    return onset if end - onset >= hold else None


class PlateauProjection(NamedTuple):
    """Result of :func:`earliest_plateau` (strains γ̇t)."""

    onset: float
    """Plateau onset of :func:`plateau_onset` if the run aggregated no more."""
    reported_at: float
    """Strain the run must reach for ``plateau_onset(..., hold=hold)`` to report it:
    onset + hold."""


def earliest_plateau(timeseries, fraction: float = 0.1, window: float | None = None,
                     column: str = "mean_size", hold: float = 0.0) -> PlateauProjection | None:
    """The soonest :func:`plateau_onset` (same arguments) could report a plateau: the onset it
    would find if ``column`` stayed at its last value from the end of the run on, i.e. if no
    further aggregation took place. A later aggregation event can only postpone it (unless it
    raised the peak rate itself).

    The run is continued flat, sampled at the median strain spacing of its last 50 samples
    (the spacing of a population that no longer changes) until the first flat window is full.
    The windows that reach past the end of the run, which :func:`plateau_onset` leaves out,
    are thus counted too: growth in the last half window delays the projected onset as it will
    delay the real one. ``window`` defaults to that of the run itself (:func:`default_window`
    of its strains). None if ``column`` never grows.
    """
    hold = _plateau_args(fraction, hold)
    s, p = _series(timeseries, column)
    w = _window(window, s)
    ds = float(np.median(np.diff(s[-51:])))
    if not ds > 0:
        ds = w / 100.0
    n_ext = min(int(np.ceil(1.5 * w / ds)) + 2, 1_000_000)
    ext = s[-1] + (1.5 * w + 2 * ds) * np.arange(1, n_ext + 1) / n_ext
    flat = {"strain": np.concatenate((s, ext)),
            column: np.concatenate((p, np.full(ext.size, p[-1])))}
    onset = plateau_onset(flat, fraction, w, column)
    if onset is None:
        return None
    return PlateauProjection(onset, onset + hold)


def plateau_reached(timeseries, fraction: float = 0.1, window: float | None = None,
                    column: str = "mean_size", hold: float = 0.0) -> float | None:
    """The onset of a plateau the run has established by its last sample, or None: the test of
    ``stop_at_plateau``. It passes when :func:`plateau_onset` (same arguments) passes and so
    does the same test with the windows that reach past the end counted too, the run continued
    flat (:func:`earliest_plateau`: its ``reported_at`` is at or before the last strain).

    :func:`plateau_onset` leaves those windows out, so an aggregation in the last half window
    weighs little or nothing in it, though it will count fully once the run goes on. ⟨P⟩ never
    decreases (an aggregation raises it, a volume doubling keeps it), so by Chebyshev's sum
    inequality any continuation can only raise the least-squares slope of such a window above
    its flat value: an event that is bound to fail the test later fails it now. Returns the
    projection's onset, which is never before :func:`plateau_onset`'s.
    """
    if plateau_onset(timeseries, fraction, window, column, hold) is None:
        return None
    return _flat_continuation_onset(timeseries, fraction, window, column, hold)


def _flat_continuation_onset(timeseries, fraction: float, window: float | None,
                             column: str = "mean_size", hold: float = 0.0) -> float | None:
    """The second half of :func:`plateau_reached`, for a run that passes :func:`plateau_onset`:
    the onset of :func:`earliest_plateau` if it is reported by the last strain, else None."""
    end = float(np.asarray(timeseries["strain"], dtype=float)[-1])
    proj = earliest_plateau(timeseries, fraction, window, column, hold)
    return proj.onset if proj is not None and proj.reported_at <= end else None


class EngineCost(NamedTuple):
    """Result of :func:`engine_cost`."""

    seconds_per_strain: float
    """Engine wall time (the summed encounter wall times, s) per unit of strain γ̇t."""
    since: float
    """Strain γ̇t from which it is measured (to the last encounter)."""
    encounters: int
    """Encounters in that span."""
    basis: str
    """``"population"``: since the population last changed (its last aggregation or volume
    doubling); ``"window"``: over the last ``window`` of strain."""


def engine_seconds(events) -> np.ndarray:
    """Engine seconds of every encounter (s): its ``cpu_time`` where recorded, else its
    ``wall_time``.

    The CPU time of the thread that ran the encounter is its wall time less any pause of the
    process and any sharing of its core with other work, so it is the time the encounter takes
    on a dedicated core. Encounters from checkpoints written before the column existed have
    NaN there and fall back to their wall time; so does a table without the column.
    """
    wall = np.asarray(events["wall_time"], dtype=float)
    columns = events.columns if hasattr(events, "columns") else events.keys()
    if "cpu_time" not in columns:
        return wall
    cpu = np.asarray(events["cpu_time"], dtype=float)
    return np.where(np.isfinite(cpu), cpu, wall)


def engine_cost(events, timeseries=None, window: float | None = None,
                min_encounters: int = 30) -> EngineCost:
    """Engine seconds per unit strain a run is spending now, to estimate the time it still needs.

    The cost of a Monte Carlo run per unit strain is set by its population: the encounter
    frequencies (eq 1) and the SD-DEM cost of each pair, which grows steeply with the sphere
    count. It changes only when the population does: at an aggregation event or a volume
    doubling (the doubled population meets twice as often per unit strain). So the estimate is
    Σ engine seconds / Δ(γ̇t) (:func:`engine_seconds`) over the encounters since the last such
    change, up to the last
    encounter, when there are at least ``min_encounters`` of them (basis ``"population"``: a
    ratio estimator of the cost rate the run keeps until it next aggregates). With fewer, the
    encounters of the last ``window`` of strain are used (basis ``"window"``; default a tenth
    of the run, :func:`default_window`).

    ``events``: the events table (strain, outcome, wall_time, cpu_time if recorded);
    ``timeseries`` (optional): the
    time series, whose ``volume`` column marks the doublings (a doubling between two samples is
    dated at the later one). Raises ``ValueError`` if there are no events.
    """
    min_encounters = _count(min_encounters, "min_encounters")
    s = np.asarray(events["strain"], dtype=float)
    wall = engine_seconds(events)
    if s.size == 0:
        raise ValueError("events: no encounters")
    end = float(s[-1])
    agg = np.asarray(events["outcome"]) == "aggregated"
    change = float(s[np.nonzero(agg)[0][-1]]) if np.any(agg) else float(s[0])
    if timeseries is not None:
        vol = np.asarray(timeseries["volume"], dtype=float)
        moved = np.nonzero(vol[1:] != vol[:-1])[0]
        if moved.size:
            change = max(change, float(np.asarray(timeseries["strain"])[moved[-1] + 1]))
    after = s > change
    if int(after.sum()) >= min_encounters and end > change:
        return EngineCost(float(wall[after].sum()) / (end - change), change,
                          int(after.sum()), "population")
    st = s if timeseries is None else np.asarray(timeseries["strain"], dtype=float)
    span = min(_window(window, st), end - float(st[0]))
    recent = s > end - span
    cost = float(wall[recent].sum()) / span if span > 0 else float("nan")
    return EngineCost(cost, end - span, int(recent.sum()), "window")


class PlateauEta(NamedTuple):
    """Result of :func:`plateau_eta`."""

    projection: PlateauProjection
    """The soonest onset and report of the plateau test (:func:`earliest_plateau`)."""
    remaining_strain: float
    """Strain γ̇t from the last encounter to ``projection.reported_at`` (0 if already past)."""
    cost: EngineCost | None
    """The current engine cost (:func:`engine_cost`); None when nothing remains."""

    @property
    def seconds(self) -> float:
        """Engine seconds to ``projection.reported_at`` at ``cost`` (0 if nothing remains)."""
        if self.cost is None:
            return 0.0
        return self.remaining_strain * self.cost.seconds_per_strain


def plateau_eta(timeseries, events, fraction: float = 0.1, window: float | None = None,
                hold: float = 0.0) -> PlateauEta | None:
    """How far a running realization is from the soonest pass of the plateau test, in strain
    and in engine time: :func:`earliest_plateau` (same ``fraction``, ``window``, ``hold``)
    measured from the last encounter, priced at :func:`engine_cost`. It is a lower bound on
    the time: every further aggregation postpones the plateau. None if ``mean_size`` has not
    grown. ``events`` as for :func:`engine_cost` (raises ``ValueError`` if empty)."""
    s = np.asarray(events["strain"], dtype=float)
    if s.size == 0:
        raise ValueError("events: no encounters")
    proj = earliest_plateau(timeseries, fraction, window, hold=hold)
    if proj is None:
        return None
    more = max(proj.reported_at - float(s[-1]), 0.0)
    cost = engine_cost(events, timeseries, window) if more > 0 else None
    return PlateauEta(proj, more, cost)


class AggregationBudget(NamedTuple):
    """Result of :func:`aggregation_budget`."""

    allowed: float
    """Aggregation events per window that keep the growth rate at ``fraction`` of its peak."""
    recent: int
    """Aggregation events in the last window of the run (to its last encounter)."""
    step: float
    """Rise of ⟨P⟩ per aggregation event in the current population, ⟨P⟩/(n − 1)."""
    window: float
    """The window (strain γ̇t)."""


def aggregation_budget(timeseries, events, fraction: float = 0.1,
                       window: float | None = None) -> AggregationBudget:
    """How many aggregation events per window the plateau test of :func:`plateau_onset`
    tolerates now, against how many the run had in its last window.

    An aggregation event joins two aggregates, so at N particles in n aggregates it raises
    ⟨P⟩ = N/n by ⟨P⟩/(n − 1). Events at a steady m per window make ⟨P⟩ grow at
    m ⟨P⟩/((n − 1) window), so the test's rate ≤ ``fraction`` × peak allows
    m ≤ fraction · peak · window (n − 1)/⟨P⟩, with the peak over the full windows, as in
    :func:`relative_growth_rate`. (A volume doubling doubles N and n: the events per strain
    double and each counts half, so the budget in ⟨P⟩ is unchanged.) ``timeseries`` needs
    strain, mean_size and n_aggregates; ``events`` strain and outcome. Raises ``ValueError``
    if ⟨P⟩ has no full window with growth, or a single aggregate is left.
    """
    if not (0.0 < fraction < 1.0):
        raise ValueError(f"fraction: must be in (0, 1), got {fraction!r}")
    _, _, peak = _full_window_rates(timeseries, window)
    w = _window(window, np.asarray(timeseries["strain"], dtype=float))
    if peak is None:
        raise ValueError(f"timeseries: no full window of {w:.3g} with growth of mean_size")
    n = int(np.asarray(timeseries["n_aggregates"])[-1])
    p = float(np.asarray(timeseries["mean_size"])[-1])
    if n < 2:
        raise ValueError("timeseries: a single aggregate is left; no further aggregation")
    step = p / (n - 1)
    ev_s = np.asarray(events["strain"], dtype=float)
    if ev_s.size == 0:
        raise ValueError("events: no encounters")
    agg = np.asarray(events["outcome"]) == "aggregated"
    recent = int(np.sum(agg & (ev_s > ev_s[-1] - w)))
    return AggregationBudget(fraction * peak * w / step, recent, step, w)

CAPTURE_PARTNERS = ("A", "B", "cluster")


def _wilson(k: np.ndarray, n: np.ndarray, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval of a binomial proportion k/n (NaN where n = 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        d = 1.0 + z * z / n
        c = (p + z * z / (2 * n)) / d
        r = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    # exact ends: 0 successes give low = 0 and n successes high = 1 (not 1 − rounding)
    low = np.where(k == 0, 0.0, np.maximum(c - r, 0.0))
    high = np.where(k == n, 1.0, np.minimum(c + r, 1.0))
    return np.where(n > 0, low, np.nan), np.where(n > 0, high, np.nan)


def _monomer_with_cluster(size_i, a_i, size_j, a_j, kind: str = "A"):
    """Masks of the encounters in which side i (resp. j) is a monomer of ``kind`` ("A" or
    "B") and the other side a cluster (P ≥ 2)."""
    n_a = 1 if kind == "A" else 0
    size_i, a_i, size_j, a_j = (np.asarray(v) for v in (size_i, a_i, size_j, a_j))
    return ((size_i == 1) & (a_i == n_a) & (size_j >= 2),
            (size_j == 1) & (a_j == n_a) & (size_i >= 2))


def capture_fraction(events, bins, partner: str = "A", z: float = 1.96,
                     sizes: tuple[int, int | None] = (2, None)) -> pl.DataFrame:
    """The aggregated fraction of the encounters of clusters (P ≥ 2) with ``partner`` per
    strain bin: an A monomer (``"A"``), a B monomer (``"B"``) or another cluster
    (``"cluster"``). Per encounter it measures what the paper's stages 3–4 turn on: a cluster
    covered by A captures the A monomers (and the A-covered clusters) it meets less and less
    often (SPEC §7); its decline at fixed partner is the shielding.

    ``events``: the events table (strain, size_i, n_a_i, size_j, n_a_j, outcome), or a list of
    them (realizations, pooled: their counts are summed per bin); ``bins``:
    increasing strain edges γ̇t (an encounter at strain s falls in [lo, hi), the last bin in
    [lo, hi] as in ``numpy.histogram``, so that edges ending at the run's last strain count its
    last encounter). Returns a polars
    DataFrame with one row per bin: strain_lo, strain_hi, encounters, aggregated, fraction
    (NaN for an empty bin) and low, high: the Wilson score interval at ``z`` standard normal
    deviates (default 95 %), which stays inside [0, 1] when few or none aggregated.
    ``sizes = (lo, hi)`` keeps the encounters whose cluster (the larger one for ``"cluster"``)
    has lo ≤ P < hi (hi None: no upper bound), to separate the ageing of the surfaces from the
    growth of the clusters, whose sampled disk (eq 1) widens with R.
    """
    if partner not in CAPTURE_PARTNERS:
        raise ValueError(f"partner: must be one of {CAPTURE_PARTNERS}, got {partner!r}")
    z = _real("z", z, 0.0)
    try:
        lo_p, hi_p = sizes
    except (TypeError, ValueError):
        raise ValueError(f"sizes: expected (lo, hi), got {sizes!r}") from None
    lo_p = _count(lo_p, "sizes")
    hi_p = None if hi_p is None else _count(hi_p, "sizes")
    if lo_p < 2 or (hi_p is not None and hi_p <= lo_p):
        raise ValueError(f"sizes: needs 2 ≤ lo < hi, got {sizes!r}")
    edges = np.asarray(bins, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or not np.all(np.isfinite(edges)) or np.any(
            np.diff(edges) <= 0):
        raise ValueError("bins: needs at least 2 finite, increasing strain edges")
    tables = list(events) if isinstance(events, (list, tuple)) else [events]
    if not tables:
        raise ValueError("events: an empty list of tables")
    try:
        s, size_i, size_j, a_i, a_j, outcome = (
            np.concatenate([np.asarray(t[c]) for t in tables])
            for c in ("strain", "size_i", "size_j", "n_a_i", "n_a_j", "outcome"))
    except (KeyError, pl.exceptions.ColumnNotFoundError) as exc:
        raise ValueError(f"events: missing column {exc}") from exc
    s = s.astype(float)
    agg = outcome == "aggregated"
    big = np.maximum(size_i, size_j)
    in_sizes = (big >= lo_p) & (True if hi_p is None else big < hi_p)
    if partner == "cluster":
        keep = (size_i >= 2) & (size_j >= 2) & in_sizes
    else:
        mono_i, mono_j = _monomer_with_cluster(size_i, a_i, size_j, a_j, partner)
        keep = (mono_i | mono_j) & in_sizes
    k = np.searchsorted(edges, s[keep], side="right") - 1
    k[s[keep] == edges[-1]] = edges.size - 2  # the last bin is closed
    inside = (k >= 0) & (k < edges.size - 1)
    n = np.bincount(k[inside], minlength=edges.size - 1).astype(float)
    hits = np.bincount(k[inside], weights=agg[keep][inside].astype(float),
                       minlength=edges.size - 1)
    low, high = _wilson(hits, n, z)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = hits / n
    return pl.DataFrame({"strain_lo": edges[:-1], "strain_hi": edges[1:],
                         "encounters": n.astype(np.int64), "aggregated": hits.astype(np.int64),
                         "fraction": frac, "low": low, "high": high})


class FractalFit(NamedTuple):
    """Result of :func:`fractal_dimension`: P = k_f (R_g/a)^d_f."""

    d_f: float
    """Mass fractal dimension: 1 / the least-squares slope of ln(R_g/a) against ln P."""
    d_f_error: float
    """Its standard error (that of the slope, by the delta method; NaN for 2 clusters)."""
    k_f: float
    """Prefactor exp(intercept)."""
    clusters: int
    """Clusters in the fit."""
    p_range: tuple[int, int]
    """Smallest and largest P fitted."""
    r_squared: float
    """Coefficient of determination of the fit. Well below 1 (a narrow range of P against the
    scatter of shapes at each P) the slope is ill-determined: regressing ln P on ln R_g
    instead would give d_f smaller by the factor r_squared."""


def last_appearances(clusters: pl.DataFrame) -> pl.DataFrame:
    """The rows of a clusters table with each aggregate ``id`` once, at its last snapshot."""
    if clusters.height == 0:
        return clusters
    return clusters.sort("snapshot").group_by("id", maintain_order=True).last()


def fractal_dimension(clusters, p_min: int = 10, p_max: int | None = None,
                      last_only: bool = True,
                      include_sphere_inertia: bool = True) -> FractalFit:
    """Mass fractal dimension of a population's clusters, P = k_f (R_g/a)^d_f: the
    least-squares fit of ln(R_g/a) = (ln P − ln k_f)/d_f over the clusters with
    p_min ≤ P ≤ p_max. (The paper could not determine it: its clusters were too small.)

    ``clusters``: a clusters table (columns ``size``, ``r_g`` in radii, and ``snapshot``,
    ``id``), or a list of them (realizations, pooled). With ``last_only`` each aggregate enters
    once, at its last snapshot (its latest, most restructured state), so the long-lived large
    clusters are not counted once per snapshot. R_g is the table's, which includes each
    sphere's own (3/5)a² (``include_sphere_inertia=False`` takes it out: the R_g of the
    centres): at small P that term lifts R_g, so d_f should be read from clusters of ten or
    more particles. Raises ``ValueError`` with fewer than 2 clusters, or when their sizes do
    not differ.
    """
    p_min = _count(p_min, "p_min")
    if p_max is not None and _count(p_max, "p_max") < p_min:
        raise ValueError(f"p_max: must be ≥ p_min = {p_min}, got {p_max}")
    tables = list(clusters) if isinstance(clusters, (list, tuple)) else [clusters]
    sizes, radii = [], []
    for t in tables:
        try:
            frame = t if isinstance(t, pl.DataFrame) else pl.DataFrame(dict(t))
            if last_only:
                frame = last_appearances(frame)
            sizes.append(frame["size"].to_numpy().astype(float))
            radii.append(frame["r_g"].to_numpy().astype(float))
        except (KeyError, pl.exceptions.ColumnNotFoundError) as exc:
            raise ValueError(f"clusters: missing column {exc}") from exc
    p = np.concatenate(sizes) if sizes else np.zeros(0)
    r = np.concatenate(radii) if radii else np.zeros(0)
    keep = (p >= p_min) & (True if p_max is None else p <= p_max)
    p, r = p[keep], r[keep]
    if not include_sphere_inertia:
        r = np.sqrt(np.maximum(r * r - 0.6, 0.0))
    if p.size < 2:
        raise ValueError(f"clusters: {p.size} cluster(s) with P ≥ {p_min}; at least 2 needed")
    if not np.all(r > 0) or not np.all(np.isfinite(r)):
        raise ValueError("clusters: r_g must be finite and > 0")
    # P is exact and R_g scatters at a given P, so R_g is regressed on P (regressing P on R_g
    # would attenuate the slope by that scatter): ln R_g = ln P / d_f − ln k_f / d_f.
    x, y = np.log(p), np.log(r)
    sxx = float(np.sum((x - x.mean()) ** 2))
    if not sxx > 0:
        raise ValueError("clusters: their sizes do not differ; no slope to fit")
    beta = float(np.sum((x - x.mean()) * (y - y.mean())) / sxx)
    if not beta > 0:
        raise ValueError(f"clusters: R_g does not grow with P (slope {beta:.3g})")
    alpha = float(y.mean() - beta * x.mean())
    res = y - (alpha + beta * x)
    se_beta = float(np.sqrt(np.sum(res**2) / (p.size - 2) / sxx)) if p.size > 2 else math.nan
    syy = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / syy if syy > 0 else 1.0
    return FractalFit(1.0 / beta, se_beta / beta**2, float(np.exp(-alpha / beta)),
                      int(p.size), (int(p.min()), int(p.max())), r2)


def capture_by_surface(results, bins=(0.0, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 1.0),
                       column: str = "phi_a_accessible", z: float = 1.96) -> pl.DataFrame:
    """The shielding mechanism per encounter: the fraction of encounters of an A monomer with a
    cluster that aggregated, against the B fraction of that cluster's surface,
    1 − ``column`` (``"phi_a_accessible"``: the surface a probe sphere can reach, or
    ``"phi_a"``: the paper's darts).

    Each encounter takes the surface of its cluster from the cluster's latest snapshot before
    it (clusters table), and only if the cluster has not grown since (same id and size, so the
    same particles; it may have restructured). ``results``: a SimulationResult or a list of
    them (pooled). ``bins``: increasing edges of the exposed B fraction in [0, 1] (an encounter
    falls in [lo, hi); the last bin includes 1). Returns a polars DataFrame, one row per bin:
    b_lo, b_hi, encounters, aggregated, fraction, low, high (Wilson interval at ``z``) and
    mean_size (the mean P of those clusters, since larger clusters are met over larger disks
    and sit at lower B fractions)."""
    z = _real("z", z, 0.0)
    edges = np.asarray(bins, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or edges[0] < 0 or (
            edges[-1] > 1):
        raise ValueError("bins: needs at least 2 increasing edges in [0, 1]")
    rs = list(results) if isinstance(results, (list, tuple)) else [results]
    if not rs:
        raise ValueError("results: an empty list")
    frames = []
    for r in rs:
        ev, cl = r.events, r.clusters
        if column not in cl.columns:
            raise ValueError(f"column: the clusters table has no {column!r}")
        mono_i, mono_j = _monomer_with_cluster(ev["size_i"], ev["n_a_i"], ev["size_j"],
                                               ev["n_a_j"])
        keep = mono_i | mono_j
        at_i = mono_i[keep]  # the monomer is side i, so the cluster is side j
        cluster = {c: np.where(at_i, ev[f"{c}_j"].to_numpy()[keep],
                               ev[f"{c}_i"].to_numpy()[keep]).astype(np.uint64)
                   for c in ("id", "size")}
        a = pl.DataFrame({"encounter": ev["encounter"].to_numpy()[keep],
                          "cid": cluster["id"], "P": cluster["size"],
                          "hit": ev["outcome"].to_numpy()[keep] == "aggregated"}
                         ).sort("encounter")
        snap = cl.select(pl.col("id").cast(a.schema["cid"]).alias("cid"),
                         pl.col("encounter").alias("snapshot_encounter"),
                         pl.col("size").cast(a.schema["P"]).alias("P_snapshot"),
                         pl.col(column).alias("phi")).sort("snapshot_encounter")
        # events count from 0 and a snapshot's ``encounter`` is the number of encounters done:
        # event k comes after the snapshots with encounter ≤ k
        j = a.join_asof(snap, left_on="encounter", right_on="snapshot_encounter", by="cid",
                        strategy="backward", check_sortedness=False)
        frames.append(j.filter(pl.col("phi").is_not_null() & pl.col("phi").is_not_nan()
                               & (pl.col("P_snapshot") == pl.col("P")))
                      .select("P", "hit", (1.0 - pl.col("phi")).alias("b")))
    d = pl.concat(frames)
    b = d["b"].to_numpy()
    k = np.searchsorted(edges, b, side="right") - 1
    k = np.where(b == edges[-1], edges.size - 2, k)  # the last bin includes its upper edge
    inside = (k >= 0) & (k < edges.size - 1)
    m = edges.size - 1
    n = np.bincount(k[inside], minlength=m).astype(float)
    hits = np.bincount(k[inside], weights=d["hit"].to_numpy()[inside].astype(float), minlength=m)
    psum = np.bincount(k[inside], weights=d["P"].to_numpy()[inside].astype(float), minlength=m)
    low, high = _wilson(hits, n, z)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac, mean_p = hits / n, psum / n
    return pl.DataFrame({"b_lo": edges[:-1], "b_hi": edges[1:],
                         "encounters": n.astype(np.int64), "aggregated": hits.astype(np.int64),
                         "fraction": frac, "low": low, "high": high, "mean_size": mean_p})
