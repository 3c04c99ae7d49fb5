"""Figures 3 and 7–10 of the paper from stored results, the data helpers behind them, and
:func:`write_figures` (public through :mod:`heteroagg.plots`).

Structure observables are read from the clusters table of the results (computed by the engine at
every snapshot, SPEC §7), so no figure recomputes them. Realizations with the same composition
x_A and shear rate form one group; a run with Ψ_A = Ψ_B = 0 is the homoaggregation reference
(every contact sticks) and is kept apart from the heteroaggregation groups.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from heteroagg._mpl import pyplot
from heteroagg.plots_mc import _as_list

__all__ = [
    "DEFAULT_SIZE_BINS",
    "binned_structure",
    "is_homoaggregation",
    "load_efficiency_maps",
    "load_runs",
    "phi_a_timeseries",
    "plot_cluster_gallery",
    "plot_coordination",
    "plot_efficiency_curves",
    "plot_efficiency_maps",
    "plot_mass_radius",
    "plot_shape_anisotropy",
    "plot_surface_composition",
    "plot_three_particle_angle",
    "split_homoaggregation",
    "write_figures",
]

#: Default edges of the cluster-size bins of Figs 9 and 10: one bin per P up to 10, then bins
#: about 25 % wide (left-closed [lo, hi)).
DEFAULT_SIZE_BINS = (2, 3, 4, 5, 6, 7, 8, 9, 10, 13, 16, 20, 25, 32, 40, 50, 64, 80, 100, 128,
                     160, 200, 256, 320, 400, 512, 640, 800, 1024)


_pyplot = pyplot


# ------------------------------------------------------------------------------ loading
def is_homoaggregation(result: Any) -> bool:
    """True for a run with Ψ_A = Ψ_B = 0 (the homoaggregation reference of Fig 10)."""
    p = result.params
    return float(p.get("psi_a", math.nan)) == 0.0 and float(p.get("psi_b", math.nan)) == 0.0


def split_homoaggregation(results: Any) -> tuple[list, list]:
    """(heteroaggregation runs, homoaggregation reference runs)."""
    rs = _as_list(results)
    return [r for r in rs if not is_homoaggregation(r)], [r for r in rs if is_homoaggregation(r)]


def _read_sweep(root: Path) -> list:
    from heteroagg.simulation import SimulationConfig, SimulationResult
    from heteroagg.sweep import RUNS_DIR, TABLES, read_manifest

    out = []
    for path in sorted((root / RUNS_DIR).glob("*.json")):
        m = read_manifest(path)
        if m is None or m.get("status") != "done":
            continue
        frames = {}
        for table in TABLES:
            f = root / m["files"][table]
            frames[table] = pl.read_parquet(f).drop("run_id", strict=False)
        out.append(SimulationResult(config=SimulationConfig.from_dict(m["config"]),
                                    params=dict(m["params"]), stop_reason=m.get("stop_reason"),
                                    **frames))
    return out


def load_runs(path: str | Path) -> list:
    """All finished runs under ``path``: a sweep directory (``_runs/`` manifests, as written by
    :func:`heteroagg.sweep.run_sweep`), a single result directory, or a directory whose
    subdirectories (searched recursively) are result directories written by
    ``SimulationResult.write_parquet``. Returns a list of SimulationResult (may be empty)."""
    from heteroagg.io import read_results

    root = Path(path)
    if not root.is_dir():
        raise ValueError(f"runs: {root} is not a directory")
    if (root / "_runs").is_dir():
        return _read_sweep(root)
    if (root / "timeseries.parquet").is_file():
        return [read_results(root)]
    out = []
    for ts in sorted(root.rglob("timeseries.parquet")):
        if any(part.startswith("_") for part in ts.relative_to(root).parts[:-1]):
            continue
        out.append(read_results(ts.parent))
    for sub in sorted(p for p in root.iterdir() if p.is_dir() and (p / "_runs").is_dir()):
        out.extend(_read_sweep(sub))
    return out


def load_efficiency_maps(path: str | Path) -> list:
    """Efficiency maps (``*.parquet`` written by ``EfficiencyMap.write_parquet``) in ``path``
    or in its ``efficiency/`` subdirectory; [] if there are none."""
    root = Path(path)
    d = root / "efficiency" if (root / "efficiency").is_dir() else root
    files = sorted(d.glob("*.parquet"))
    if not files:
        return []
    from heteroagg.efficiency import read_efficiency_map

    maps = []
    for f in files:
        try:
            maps.append(read_efficiency_map(f))
        except (KeyError, ValueError, json.JSONDecodeError):
            continue
    return maps


# ------------------------------------------------------------------------------ data helpers
def _key(r: Any) -> tuple[float, float]:
    return float(r.config.x_a), float(r.params.get("shear_rate", math.nan))


def _cluster_rows(results: Any, shape: bool = False) -> pl.DataFrame:
    """Snapshot clusters of every run with x_a, shear_rate and realization columns; with
    ``shape`` also R_g1..R_g3 and anisotropy computed from the stored coordinates
    (:func:`heteroagg.analysis.analyse_clusters`, sphere term included like ``r_g``)."""
    from heteroagg.analysis import analyse_clusters

    frames = []
    for k, r in enumerate(_as_list(results)):
        x_a, rate = _key(r)
        c = r.clusters
        if c.height == 0:
            continue
        if shape:
            sh = analyse_clusters(r.particles, 1.0, methods=(), include_sphere_inertia=True)
            c = c.join(sh.select(pl.col("snapshot").cast(c.schema["snapshot"]),
                                 pl.col("aggregate").cast(c.schema["id"]).alias("id"),
                                 "R_g1", "R_g2", "R_g3", "anisotropy"),
                       on=["snapshot", "id"], how="left")
        frames.append(c.with_columns(pl.lit(x_a).alias("x_a"), pl.lit(rate).alias("shear_rate"),
                                     pl.lit(k).alias("realization")))
    if not frames:
        return pl.DataFrame()
    return pl.concat(frames, how="diagonal_relaxed")


def binned_structure(clusters: pl.DataFrame, column: str,
                     bins: Sequence[float] = DEFAULT_SIZE_BINS,
                     by: Sequence[str] = ("x_a", "shear_rate")) -> pl.DataFrame:
    """Mean and standard deviation (ddof = 0) of a per-cluster ``column`` (e.g. n_c_minority,
    theta_mean) over every snapshot cluster in each size bin [bins[k], bins[k+1]) of P (column
    ``size``), per group ``by``. Null/NaN values (no B, no ABA triple) are left out.

    Returns columns ``by`` …, p_lo, p_hi, p_mean (mean P of the counted clusters), mean, std,
    count; bins without data are omitted. ``clusters`` may come from one run or many (add the
    ``by`` columns yourself, or use the figure functions, which do)."""
    edges = np.asarray(bins, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("bins: expected at least two strictly increasing edges")
    if column not in clusters.columns:
        raise ValueError(f"column: {column!r} is not in the clusters table")
    by = [b for b in by if b in clusters.columns]
    df = clusters.filter(pl.col(column).is_not_null() & pl.col(column).is_not_nan())
    size = df["size"].cast(pl.Float64).to_numpy()
    idx = np.searchsorted(edges, size, side="right") - 1
    df = df.with_columns(pl.Series("_bin", idx)).filter(
        (pl.col("_bin") >= 0) & (pl.col("_bin") < edges.size - 1))
    out = (
        df.group_by([*by, "_bin"])
        .agg(pl.col("size").cast(pl.Float64).mean().alias("p_mean"),
             pl.col(column).mean().alias("mean"),
             pl.col(column).std(ddof=0).alias("std"),
             pl.len().alias("count"))
        .sort([*by, "_bin"])
    )
    b = out["_bin"].to_numpy()
    return out.with_columns(pl.Series("p_lo", edges[b]), pl.Series("p_hi", edges[b + 1])).select(
        [*by, "p_lo", "p_hi", "p_mean", "mean", "std", "count"])


def phi_a_timeseries(results: Any, column: str = "phi_a") -> pl.DataFrame:
    """⟨φ_A⟩ over the clusters (P ≥ 2, monomers excluded) of each snapshot, averaged over the
    realizations of each (x_A, γ̇) group at equal snapshot index (snapshots present in every
    realization). Columns: x_a, shear_rate, snapshot, encounter, strain (γ̇t), time (s),
    phi_a (mean), n_realizations."""
    rows = []
    groups: dict[tuple[float, float], list] = {}
    for r in _as_list(results):
        groups.setdefault(_key(r), []).append(r)
    for (x_a, rate), rs in sorted(groups.items()):
        per = []
        for r in rs:
            c = r.clusters
            if c.height == 0:
                continue
            ev = r.events.select(pl.col("encounter") + 1, "strain")
            snap = (c.group_by("snapshot", "encounter")
                    .agg(pl.col(column).mean().alias("phi"))
                    .join(ev, on="encounter", how="left"))
            per.append(snap)
        if len(per) != len(rs):
            continue
        agg = (pl.concat(per).group_by("snapshot")
               .agg(pl.col("encounter").first(), pl.col("strain").mean(),
                    pl.col("phi").mean(), pl.len().alias("n_realizations"))
               .filter(pl.col("n_realizations") == len(rs)).sort("snapshot"))
        for row in agg.iter_rows(named=True):
            rows.append({"x_a": x_a, "shear_rate": rate, "snapshot": row["snapshot"],
                         "encounter": row["encounter"], "strain": row["strain"],
                         "time": row["strain"] / rate, column: row["phi"],
                         "n_realizations": row["n_realizations"]})
    schema = {"x_a": pl.Float64, "shear_rate": pl.Float64, "snapshot": pl.Int64,
              "encounter": pl.Int64, "strain": pl.Float64, "time": pl.Float64,
              column: pl.Float64, "n_realizations": pl.Int64}
    return pl.DataFrame(rows, schema=schema)


# ------------------------------------------------------------------------------ Fig 3
def _psi_label(m: Any) -> str:
    return f"{1e3 * m.psi_alpha:+.1f}/{1e3 * m.psi_beta:+.1f} mV"


def plot_efficiency_maps(maps: Sequence, ax=None, title: str | None = None):
    """Paper Fig 3a/b: aggregation cross sections of several maps in one quadrant (x, y in
    radii): the aggregated nodes of each map as open squares of its colour (nested: smaller for
    maps of smaller η, so overlapping sections stay visible), the Smoluchowski quarter circle
    dotted. ``maps`` are :class:`heteroagg.efficiency.EfficiencyMap` objects. Returns the Axes."""
    plt = _pyplot()
    maps = list(maps)
    if not maps:
        raise ValueError("maps: expected at least one efficiency map")
    if ax is None:
        _, ax = plt.subplots(figsize=(4.6, 4.2), layout="constrained")
    order = sorted(maps, key=lambda m: -m.efficiency)
    side = max(float(m.side) for m in maps)
    colors = _pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    for k, m in enumerate(order):
        t = m.table.filter(pl.col("outcome") == "aggregated")
        size = 70.0 * (1.0 - 0.8 * k / max(len(order), 1))
        ax.scatter(t["x"].to_numpy(), t["y"].to_numpy(), s=size, marker="s", facecolor="none",
                   edgecolor=colors[k % len(colors)], linewidths=1.2,
                   label=f"{_psi_label(m)}: η = {m.efficiency:.3f}")
    th = np.linspace(0, np.pi / 2, 200)
    ax.plot(2 * np.cos(th), 2 * np.sin(th), ":", color="k", label="Smoluchowski")
    ax.set_xlim(0, side)
    ax.set_ylim(0, side)
    ax.set_aspect("equal")
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")
    ax.legend(fontsize=6, loc="upper right")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def plot_efficiency_curves(maps: Sequence, ax=None):
    """Paper Fig 3c: η of every map against |Ψ| (mV), like pairs (Ψα = Ψβ) and unlike pairs
    (Ψα = −Ψβ) as two curves. Returns the Axes."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(4.6, 3.6), layout="constrained")
    for like, label, mk in ((True, "like (Ψα = Ψβ)", "o-"), (False, "unlike (Ψα = −Ψβ)", "s-")):
        pts = sorted((abs(m.psi_alpha) * 1e3, m.efficiency) for m in maps
                     if (m.psi_alpha * m.psi_beta >= 0) == like)
        if pts:
            x, y = zip(*pts, strict=True)
            ax.plot(x, y, mk, label=label)
    ax.axhline(1.0, color="0.7", lw=0.8)
    ax.set_ylim(0.0, max(1.1, max((m.efficiency for m in maps), default=1.0) * 1.05))
    ax.set_xlabel("|Ψ| (mV)")
    ax.set_ylabel("aggregation efficiency η")
    ax.legend(fontsize=8)
    return ax


# ------------------------------------------------------------------------------ Fig 7
def _snapshot_clusters(result: Any, count: int) -> list[tuple[np.ndarray, np.ndarray, float, int]]:
    c, p = result.clusters, result.particles
    if c.height == 0:
        return []
    last = c["snapshot"].max()
    top = (c.filter(pl.col("snapshot") == last).sort(["size", "id"], descending=[True, False])
           .head(count))
    out = []
    for row in top.iter_rows(named=True):
        sub = p.filter((pl.col("snapshot") == last) & (pl.col("id") == row["id"])).sort("index")
        pos = sub.select("x", "y", "z").to_numpy()
        out.append((pos, sub["type"].to_numpy().astype(np.int64), float(row["phi_a"]),
                    int(row["size"])))
    return out


def plot_cluster_gallery(results: Any, compositions: Sequence[float] | None = None,
                         per_composition: int = 3):
    """Paper Fig 7: the largest clusters of the last snapshot of one realization per
    composition (default: the smallest and the largest x_A present), each as a 3-D rendering
    (spheres, A blue, B red) above its projected berry picture titled with P and the stored
    φ_A (paper's dart method). Returns the Figure."""
    from heteroagg.plots_structure import plot_cluster_3d, plot_cluster_projection

    plt = _pyplot()
    rs, _ = split_homoaggregation(results)
    by_x: dict[float, Any] = {}
    for r in rs:
        if r.clusters.height:
            by_x.setdefault(float(r.config.x_a), r)
    if not by_x:
        raise ValueError("results: no cluster snapshots to render")
    xs = sorted(by_x)
    if compositions is None:
        compositions = [xs[0]] if len(xs) == 1 else [xs[0], xs[-1]]
    chosen = [(x, _snapshot_clusters(by_x[x], per_composition)) for x in compositions
              if x in by_x]
    ncol = sum(len(cl) for _, cl in chosen)
    fig = plt.figure(figsize=(2.2 * ncol, 4.6), layout="constrained")
    col = 0
    for x, clusters in chosen:
        for pos, types, phi, size in clusters:
            ax3 = fig.add_subplot(2, ncol, col + 1, projection="3d")
            plot_cluster_3d(pos, types, 1.0, ax=ax3, style="scatter" if size > 60 else "surface",
                            resolution=10)
            ax3.set_title(f"x_A = {x:.2f}", fontsize=8)
            ax2 = fig.add_subplot(2, ncol, ncol + col + 1)
            plot_cluster_projection(pos, types, 1.0, ax=ax2, phi_a=phi)
            ax2.title.set_fontsize(8)
            col += 1
    return fig


# ------------------------------------------------------------------------------ Figs 8–10
def _group_label(x_a: float, rate: float) -> str:
    return f"x_A = {x_a:.2f}, γ̇ = {rate:g} s⁻¹"


def plot_surface_composition(results: Any, ax=None, column: str = "phi_a"):
    """Paper Fig 8: ⟨φ_A⟩ of the clusters (monomers excluded) against t (s), one curve per
    (x_A, γ̇) with a dashed line at φ_A = x_A. ``column="phi_a_accessible"`` plots the
    probe-accessible variant. Returns the Axes."""
    plt = _pyplot()
    rs, _ = split_homoaggregation(results)
    data = phi_a_timeseries(rs, column)
    if data.height == 0:
        raise ValueError("results: no cluster snapshots")
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")
    for (x_a, rate), sub in data.group_by(["x_a", "shear_rate"], maintain_order=True):
        (line,) = ax.plot(sub["time"].to_numpy(), sub[column].to_numpy(), "o-", ms=3,
                          label=_group_label(x_a, rate))
        ax.axhline(x_a, ls="--", lw=0.8, color=line.get_color())
    ax.set_xlabel("t (s)")
    ax.set_ylabel("⟨φ_A⟩" if column == "phi_a" else "⟨φ_A⟩ (probe-accessible)")
    ax.legend(fontsize=7)
    return ax


def _plot_binned(results: Any, column: str, ylabel: str, ax, bins, homo: bool,
                 shape: bool = False):
    plt = _pyplot()
    hetero, ref = split_homoaggregation(results)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")
    sets = [(hetero, None)] + ([(ref, "homoaggregation (Ψ = 0)")] if homo and ref else [])
    drawn = 0
    for rs, fixed in sets:
        if not rs:
            continue
        rows = _cluster_rows(rs, shape=shape)
        if rows.height == 0:
            continue
        if fixed is not None:
            groups = [((), binned_structure(rows, column, bins, by=()))]
        else:
            data = binned_structure(rows, column, bins)
            groups = list(data.group_by(["x_a", "shear_rate"], maintain_order=True))
        for key, sub in groups:
            label = fixed or _group_label(*key)
            ax.errorbar(sub["p_mean"].to_numpy(), sub["mean"].to_numpy(),
                        yerr=sub["std"].to_numpy(), fmt="s--" if fixed else "o-", ms=3,
                        capsize=2, lw=1, color="k" if fixed else None, label=label)
            drawn += 1
    if drawn == 0:
        raise ValueError(f"results: no defined {column} values")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("cluster size P")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    return ax


def plot_coordination(results: Any, ax=None, bins: Sequence[float] = DEFAULT_SIZE_BINS):
    """Paper Fig 9: ⟨n_c⟩ of the minority particles against the cluster size P (bins
    ``bins``, every snapshot cluster counted), error bars one standard deviation. Returns the
    Axes."""
    return _plot_binned(results, "n_c_minority", "⟨n_c⟩ of minority particles", ax, bins,
                        homo=False)


def plot_three_particle_angle(results: Any, ax=None, bins: Sequence[float] = DEFAULT_SIZE_BINS):
    """Paper Fig 10: mean three-particle angle ⟨θ_ABA⟩ (degrees, eq 13) of the clusters against
    P, error bars one standard deviation over the clusters of a bin, with the homoaggregation
    reference (runs with Ψ_A = Ψ_B = 0, where the A/B labels are independent of the structure,
    so θ_ABA samples all three-particle angles). Returns the Axes."""
    return _plot_binned(results, "theta_mean", "⟨θ⟩ (degrees)", ax, bins, homo=True)


def plot_shape_anisotropy(results: Any, ax=None, bins: Sequence[float] = DEFAULT_SIZE_BINS):
    """Relative shape anisotropy κ² of the gyration tensor (0 isotropic, 1 a straight chain;
    :func:`heteroagg.analysis.shape_anisotropy`) of the snapshot clusters against P, error bars
    one standard deviation over the clusters of a bin, with the homoaggregation reference if
    given. Not a figure of the paper; κ² is computed here from the stored coordinates. Returns
    the Axes."""
    return _plot_binned(results, "anisotropy", "shape anisotropy κ²", ax, bins, homo=True,
                        shape=True)


def plot_mass_radius(results: Any, ax=None, p_min: int = 10):
    """Cluster size P against R_g/a (log–log), every aggregate of P ≥ 2 once, at its last
    snapshot, one colour per (x_A, γ̇), with the fit P = k_f (R_g/a)^d_f over P ≥ ``p_min``
    (:func:`heteroagg.analysis.fractal_dimension`; d_f ± its standard error and R² in the
    legend) for the groups with at least 3 such clusters. Not a figure of the paper, whose
    clusters were too small for a fractal dimension. Returns the Axes."""
    from heteroagg.analysis import fractal_dimension, last_appearances
    from heteroagg.plots_mc import group_results

    plt = _pyplot()
    rs, _ = split_homoaggregation(results)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")
    drawn = 0
    for (x_a, rate), group in group_results(rs).items():
        last = [last_appearances(r.clusters) for r in group if r.clusters.height]
        if not last:
            continue
        pts = pl.concat([t.select("size", "r_g") for t in last])
        (dots,) = ax.plot(pts["r_g"].to_numpy(), pts["size"].to_numpy(), "o", ms=3, alpha=0.6,
                          label=_group_label(x_a, rate))
        drawn += 1
        if int((pts["size"] >= p_min).sum()) >= 3:
            fit = fractal_dimension(last, p_min, last_only=False)
            p = np.geomspace(fit.p_range[0], fit.p_range[1], 20)
            ax.plot((p / fit.k_f) ** (1 / fit.d_f), p, "-", color=dots.get_color(),
                    label=f"d_f = {fit.d_f:.2f} ± {fit.d_f_error:.2f} (P ≥ {p_min}, "
                          f"{fit.clusters} clusters, R² = {fit.r_squared:.2f})")
    if drawn == 0:
        raise ValueError("results: no cluster snapshots")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(ScalarFormatter())
    # R_g spans less than a decade: label its minor ticks too, not those of P
    ax.xaxis.set_minor_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("R_g / a")
    ax.set_ylabel("cluster size P")
    ax.legend(fontsize=7)
    return ax


# ------------------------------------------------------------------------------ all figures
def _save(fig, out: Path, name: str, formats: Sequence[str], dpi: int) -> list[Path]:
    paths = []
    for fmt in formats:
        p = out / f"{name}.{fmt}"
        fig.savefig(p, dpi=dpi)
        paths.append(p)
    _pyplot().close(fig)
    return paths


def write_figures(runs: Any, out: str | Path, *, maps: Sequence | None = None, params=None,
                  formats: Sequence[str] = ("png", "pdf"), dpi: int = 110) -> dict[str, list]:
    """Write every figure the data allows into ``out`` (created) as ``fig<k>_<name>.<fmt>``,
    and ``mass_radius.<fmt>`` (:func:`plot_mass_radius`, not in the paper).

    ``runs``: SimulationResults or a directory for :func:`load_runs` (its ``efficiency/``
    subdirectory also supplies the efficiency maps unless ``maps`` is given). Fig 2 is always
    written (from ``params``, default Table 1). Returns {figure name: [paths]}; figures without
    data are skipped (their name maps to [])."""
    from heteroagg.plots import (
        plot_mean_size,
        plot_monomer_decay,
        plot_pair_potentials,
        plot_size_classes,
    )

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(runs, (str, Path)):
        root = Path(runs)
        results = load_runs(root)
        if maps is None:
            maps = load_efficiency_maps(root)
    else:
        results = _as_list(runs) if runs is not None else []
    maps = list(maps or [])
    hetero, _ = split_homoaggregation(results)
    plt = _pyplot()
    written: dict[str, list] = {}

    def make(name, draw):
        try:
            fig = draw()
        except ValueError:
            written[name] = []
            plt.close("all")
            return
        written[name] = _save(fig, out, name, formats, dpi)

    def axes_fig(fn, *args, size=(5.5, 4.2), **kw):
        fig, ax = plt.subplots(figsize=size, layout="constrained")
        fn(*args, ax=ax, **kw)
        return fig

    make("fig2_potentials", lambda: axes_fig(plot_pair_potentials, params))
    if maps:
        def fig3():
            fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
            like = [m for m in maps if m.psi_alpha * m.psi_beta >= 0]
            unlike = [m for m in maps if m.psi_alpha * m.psi_beta < 0]
            if like:
                plot_efficiency_maps(like, ax=axes[0], title="(a) like pairs")
            if unlike:
                plot_efficiency_maps(unlike, ax=axes[1], title="(b) unlike pairs")
            plot_efficiency_curves(maps, ax=axes[2])
            axes[2].set_title("(c)", fontsize=9)
            return fig
        make("fig3_efficiency", fig3)
    else:
        written["fig3_efficiency"] = []
    if hetero:
        ten = [r for r in hetero if r.params.get("shear_rate") == min(
            rr.params.get("shear_rate") for rr in hetero)]
        # eq 12 needs η_AB of the runs' unlike pair, from a stored map (else no curve).
        pa, pb = ten[0].params.get("psi_a"), ten[0].params.get("psi_b")
        eta = next((m.efficiency for m in maps if pa is not None and pb is not None
                    and math.isclose(m.psi_alpha, pa, abs_tol=1e-6)
                    and math.isclose(m.psi_beta, pb, abs_tol=1e-6)), None)
        make("fig4_monomer_decay",
             lambda: axes_fig(plot_monomer_decay, ten, size=(6.5, 4.8), eta_ab=eta))
        make("fig5_mean_size", lambda: axes_fig(plot_mean_size, hetero))
        high = max(r.config.x_a for r in ten)
        make("fig6_size_classes",
             lambda: plot_size_classes([r for r in ten if r.config.x_a == high]))
        make("fig7_clusters", lambda: plot_cluster_gallery(ten))
        make("fig8_surface_composition", lambda: axes_fig(plot_surface_composition, ten))
        make("fig9_coordination", lambda: axes_fig(plot_coordination, ten))
        ten_homo = ten + [r for r in results if is_homoaggregation(r)]
        make("fig10_three_particle_angle", lambda: axes_fig(plot_three_particle_angle, ten_homo))
        make("mass_radius", lambda: axes_fig(plot_mass_radius, ten))
    return written
