"""Population-dynamics figures of the paper (Figs 4–6) from Monte Carlo results.

Realizations with the same composition x_A and shear rate are averaged at equal encounter index
(as the paper averages its realizations). matplotlib is imported lazily (Agg without a display).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import polars as pl

from heteroagg._mpl import pyplot

__all__ = [
    "average_timeseries",
    "eq12_rate",
    "group_results",
    "monomer_decay_slopes",
    "aggregation_budget_series",
    "plot_aggregation_budget",
    "plot_capture_by_surface",
    "plot_capture_fraction",
    "plot_mean_size",
    "plot_monomer_decay",
    "plot_size_classes",
]


_pyplot = pyplot


def _as_list(results: Any) -> list:
    if hasattr(results, "timeseries"):
        return [results]
    out = list(results)
    if not out:
        raise ValueError("results: expected at least one SimulationResult")
    return out


def group_results(results: Any) -> dict[tuple[float, float], list]:
    """Group results by (x_A, shear rate in 1/s), sorted by key."""
    groups: dict[tuple[float, float], list] = {}
    for r in _as_list(results):
        key = (float(r.config.x_a), float(r.params.get("shear_rate", math.nan)))
        groups.setdefault(key, []).append(r)
    return dict(sorted(groups.items()))


def average_timeseries(results: Any) -> pl.DataFrame:
    """Mean of the time series over realizations at equal encounter index (rows present in all
    realizations only); adds ``n_realizations``."""
    rs = _as_list(results)
    frames = [r.timeseries.with_columns(pl.lit(k).alias("_r")) for k, r in enumerate(rs)]
    cols = [c for c in rs[0].timeseries.columns if c != "encounter"]
    return (
        pl.concat(frames)
        .group_by("encounter")
        .agg([pl.col(c).cast(pl.Float64).mean() for c in cols] + [pl.len().alias("n_realizations")])
        .filter(pl.col("n_realizations") == len(rs))
        .sort("encounter")
    )


def eq12_rate(x_a: Any, params: Any = None, eta_ab: float = 1.0,
              volume_fraction: float = 1e-4) -> np.ndarray:
    """Initial monomer disappearance rate −dn_A/dt (m⁻³ s⁻¹) of paper eq 12:
    k n_tot,0² x_A (1 − x_A), k = η_AB (4/3) γ̇ (2a)³, n_tot,0 = φ / ((4/3)πa³).
    ``params`` needs ``radius`` (m) and ``shear_rate`` (1/s); default 500 nm, 10 s⁻¹."""
    a = getattr(params, "radius", 500e-9) if params is not None else 500e-9
    g = getattr(params, "shear_rate", 10.0) if params is not None else 10.0
    if not (a > 0 and g > 0 and volume_fraction > 0 and eta_ab >= 0):
        raise ValueError("params: radius, shear_rate, volume_fraction must be > 0, eta_ab ≥ 0")
    x = np.asarray(x_a, dtype=float)
    k = eta_ab * (4.0 / 3.0) * g * (2 * a) ** 3
    n_tot0 = volume_fraction / (4.0 / 3.0 * math.pi * a**3)
    return k * n_tot0**2 * x * (1 - x)


def monomer_decay_slopes(results: Any, n_fit: int = 8) -> pl.DataFrame:
    """Least-squares lines through the first ``n_fit`` samples after the start (encounters
    sample_every … n_fit·sample_every, the paper's first 8 points = 80 encounters) of the
    realization-averaged n_A/n_A0 against t, per (x_A, γ̇) group.

    Columns: x_a, shear_rate, slope (1/s, d(n_A/n_A0)/dt), intercept, rate (−dn_A/dt in
    m⁻³ s⁻¹ = −slope · n_A0, with n_A0 = x_A φ/((4/3)πa³)), n_realizations."""
    if n_fit < 2:
        raise ValueError(f"n_fit: must be ≥ 2, got {n_fit}")
    rows = []
    for (x_a, rate), rs in group_results(results).items():
        ts = average_timeseries(rs)
        sub = ts.filter(pl.col("encounter") > 0).head(n_fit)
        if sub.height < 2:
            raise ValueError(f"results: fewer than 2 samples to fit for x_a = {x_a}")
        slope, intercept = np.polyfit(sub["time"].to_numpy(), sub["monomer_a"].to_numpy(), 1)
        a = rs[0].params.get("radius", 500e-9)
        n_a0 = x_a * rs[0].config.volume_fraction / (4.0 / 3.0 * math.pi * a**3)
        rows.append({"x_a": x_a, "shear_rate": rate, "slope": slope, "intercept": intercept,
                     "rate": -slope * n_a0, "n_realizations": len(rs)})
    return pl.DataFrame(rows)


def _label(key: tuple[float, float]) -> str:
    return f"x_A = {key[0]:.2f}, γ̇ = {key[1]:g} s⁻¹"


def plot_monomer_decay(results: Any, ax=None, *, n_fit: int = 8, eta_ab: float | None = None,
                       inset: bool = True):
    """Paper Fig. 4: n_A/n_A0 against t (s) with least-squares lines over the first ``n_fit``
    samples; inset: −dn_A/dt (m⁻³ s⁻¹) against x_A with eq 12 at efficiency ``eta_ab``
    (e.g. :func:`heteroagg.efficiency_ab` of the runs' parameters; None, the default, draws no
    curve rather than one at an assumed η). Returns the Axes."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    groups = group_results(results)
    fits = monomer_decay_slopes(results, n_fit=n_fit)
    for (key, rs), fit in zip(groups.items(), fits.iter_rows(named=True), strict=True):
        ts = average_timeseries(rs)
        t = ts["time"].to_numpy()
        (line,) = ax.plot(t, ts["monomer_a"].to_numpy(), "o", ms=3, label=_label(key))
        t_fit = t[: n_fit + 1]
        ax.plot(t_fit, fit["intercept"] + fit["slope"] * t_fit, "-", color=line.get_color())
    ax.set_xlabel("t (s)")
    ax.set_ylabel("n_A / n_A,0")
    ax.legend(fontsize=8)
    if inset:
        ins = ax.inset_axes([0.55, 0.45, 0.4, 0.3])
        ins.plot(fits["x_a"].to_numpy(), fits["rate"].to_numpy(), "s", ms=4)
        if eta_ab is not None:
            first = next(iter(groups.values()))[0]

            class _P:
                radius = first.params.get("radius", 500e-9)
                shear_rate = first.params.get("shear_rate", 10.0)

            x = np.linspace(0.5, 1.0, 101)
            ins.plot(x, eq12_rate(x, _P, eta_ab, first.config.volume_fraction), "-", lw=1)
        ins.set_xlabel("x_A", fontsize=7)
        ins.set_ylabel("−dn_A/dt (m⁻³s⁻¹)", fontsize=7)
        ins.tick_params(labelsize=6)
    return ax


def plot_mean_size(results: Any, ax=None, realizations: bool = False,
                   plateau: bool | dict = False):
    """Paper Fig. 5: number-average size ⟨P⟩ against γ̇t, one curve per (x_A, γ̇): the mean
    over its realizations (at equal encounter index, so over the strain all of them reached).

    ``realizations=True`` also draws every realization (thin, same colour), to its own end.
    ``plateau=True`` marks, on each realization that has one, the plateau onset of
    :func:`heteroagg.analysis.plateau_onset` by a dot; a dict instead of True is passed to it as
    keyword arguments (e.g. ``{"window": 1e4, "hold": 2e4}``). Returns the Axes."""
    from heteroagg.analysis import plateau_onset

    if isinstance(plateau, dict):
        plateau_kw, plateau = dict(plateau), True
    else:
        plateau_kw = {}

    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    for key, rs in group_results(results).items():
        ts = average_timeseries(rs)
        (line,) = ax.plot(ts["strain"].to_numpy(), ts["mean_size"].to_numpy(), "-",
                          label=_label(key) + (f" (mean of {len(rs)})" if len(rs) > 1 else ""))
        for r in rs:
            t = r.timeseries
            if realizations and len(rs) > 1:
                ax.plot(t["strain"].to_numpy(), t["mean_size"].to_numpy(), "-", lw=0.6,
                        alpha=0.6, color=line.get_color())
            onset = plateau_onset(t, **plateau_kw) if plateau and t.height >= 3 else None
            if onset is not None:
                s = t["strain"].to_numpy()
                p = t["mean_size"].to_numpy()
                ax.plot([onset], [np.interp(onset, s, p)], "o", color=line.get_color(), ms=5)
    ax.set_xlabel("γ̇t")
    ax.set_ylabel("⟨P⟩")
    ax.legend(fontsize=8)
    return ax


def plot_size_classes(results: Any, axes: Sequence | None = None):
    """Paper Fig. 6: monomer A, monomer B, small (2 ≤ P < 10) and large (P ≥ 10) cluster
    concentrations (normalised as in SPEC §7) against t, one panel per (x_A, γ̇). Returns the
    Figure."""
    plt = _pyplot()
    groups = group_results(results)
    if axes is None:
        fig, axes = plt.subplots(1, len(groups), figsize=(4.5 * len(groups), 4), squeeze=False)
        axes = axes[0]
    else:
        axes = list(axes)
        if len(axes) < len(groups):
            raise ValueError(f"axes: need {len(groups)} axes, got {len(axes)}")
        fig = axes[0].figure
    for ax, (key, rs) in zip(axes[: len(groups)], groups.items(), strict=True):
        ts = average_timeseries(rs)
        t = ts["time"].to_numpy()
        for col, label in (("monomer_a", "monomer A"), ("monomer_b", "monomer B"),
                           ("small", "small (2 ≤ P < 10)"), ("large", "large (P ≥ 10)")):
            ax.plot(t, ts[col].to_numpy(), label=label)
        ax.set_title(_label(key), fontsize=9)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("normalised concentration")
    axes[0].legend(fontsize=8)
    return fig


_PARTNER_LABEL = {"A": "A monomer", "B": "B monomer", "cluster": "cluster"}


def _draw_fractions(ax, x, table: pl.DataFrame, fmt: str, label: str,
                    min_encounters: int = 1) -> None:
    """Binomial fractions of a table (encounters, aggregated, fraction, low, high) at ``x``:
    points with their interval where some aggregated, ▽ at the upper bound where none did;
    bins with fewer than ``min_encounters`` encounters are left out."""
    n, k = table["encounters"].to_numpy(), table["aggregated"].to_numpy()
    f, lo, hi = (table[c].to_numpy() for c in ("fraction", "low", "high"))
    enough = n >= max(min_encounters, 1)
    some = (k > 0) & enough
    bar = ax.errorbar(x[some], f[some], yerr=(f[some] - lo[some], hi[some] - f[some]), fmt=fmt,
                      ms=4, capsize=2, label=label)
    none = (k == 0) & enough
    if np.any(none):
        ax.plot(x[none], hi[none], "v", mfc="none", color=bar[0].get_color(), ms=5)


def plot_capture_fraction(results: Any, bins: Any = 10, partners: Sequence[str] = ("A",
                          "cluster"), ax=None):
    """The shielding per encounter: the aggregated fraction of cluster encounters with each
    partner (:func:`heteroagg.analysis.capture_fraction`) against γ̇t, the realizations of
    each (x_A, γ̇) pooled, with 95 % Wilson intervals on a log axis. A bin in which none
    aggregated is drawn as ▽ at its upper bound. ``bins``: strain edges, or a number of equal
    bins up to the longest run. Returns the Axes."""
    from heteroagg.analysis import capture_fraction

    plt = _pyplot()
    rs = _as_list(results)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    if np.ndim(bins) == 0:
        if not (isinstance(bins, (int, np.integer)) and bins >= 1):
            raise ValueError(f"bins: must be strain edges or a positive integer, got {bins!r}")
        end = max(float(r.events["strain"].max() or 0.0) for r in rs)
        bins = np.linspace(0.0, end if end > 0 else 1.0, int(bins) + 1)
    for key, group in group_results(rs).items():
        for partner, marker in zip(partners, "osd^", strict=False):
            pooled = capture_fraction([r.events for r in group], bins, partner)
            mid = 0.5 * (pooled["strain_lo"].to_numpy() + pooled["strain_hi"].to_numpy())
            _draw_fractions(ax, mid, pooled, marker,
                            f"{_label(key)}, with {_PARTNER_LABEL[partner]}")
    ax.set_yscale("log")
    ax.set_xlabel("γ̇t")
    ax.set_ylabel("aggregated fraction of cluster encounters")
    ax.legend(fontsize=7)
    return ax



def aggregation_budget_series(result: Any, fraction: float | None = None,
                              window: float | None = None) -> pl.DataFrame:
    """:func:`heteroagg.analysis.aggregation_budget` of one realization at the end of every
    ``window`` of strain from the first full window with growth on (and at its last
    encounter), each from the run up to that point. ``fraction`` and ``window`` default to the
    run's plateau test (``config.plateau_fraction``, ``config.plateau_window``). Columns:
    strain, recent (aggregation events of the window ending there), allowed,
    ratio = recent / allowed."""
    from heteroagg.analysis import aggregation_budget

    fraction = result.config.plateau_fraction if fraction is None else fraction
    window = result.config.plateau_window if window is None else window
    ts, ev = result.timeseries, result.events
    if ev.height == 0:
        raise ValueError("results: no encounters")
    end = float(ev["strain"][-1])
    rows = []
    for e in [*np.arange(window, end, window).tolist(), end]:
        try:
            b = aggregation_budget(ts.filter(pl.col("strain") <= e),
                                   ev.filter(pl.col("strain") <= e), fraction, window)
        except ValueError:
            continue  # no full window with growth yet
        rows.append({"strain": e, "recent": b.recent, "allowed": b.allowed,
                     "ratio": b.recent / b.allowed})
    if not rows:
        raise ValueError(f"results: no full window of {window:g} with growth")
    return pl.DataFrame(rows)


def plot_aggregation_budget(results: Any, ax=None, fraction: float | None = None,
                            window: float | None = None):
    """How far each realization is from the plateau test: the aggregation events of each
    window of strain over those the test tolerates at that point
    (:func:`aggregation_budget_series`; defaults: each run's own plateau settings); the test
    can pass only once the ratio stays at or below 1 (dotted line). Returns the Axes."""
    plt = _pyplot()
    rs = _as_list(results)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.0))
    for r in rs:
        b = aggregation_budget_series(r, fraction, window)
        ax.plot(b["strain"].to_numpy(), b["ratio"].to_numpy(), "o-", ms=3,
                label=f"x_A = {r.config.x_a:.2f}, seed {r.seed}")
    ax.axhline(1.0, ls=":", color="k", lw=1)
    ax.set_yscale("log")
    ax.set_xlabel("γ̇t")
    ax.set_ylabel("aggregations per window / allowed by the plateau test")
    ax.legend(fontsize=7)
    return ax


def plot_capture_by_surface(results: Any, ax=None, bins: Any = (0.0, 0.02, 0.05, 0.1, 0.2,
                            0.35, 0.5, 1.0), column: str = "phi_a_accessible",
                            min_encounters: int = 20):
    """The shielding mechanism: the fraction of A monomers a cluster captures against the B
    fraction of its surface (:func:`heteroagg.analysis.capture_by_surface`), the realizations
    of each (x_A, γ̇) pooled, 95 % Wilson intervals, log–log; bins with fewer than
    ``min_encounters`` encounters are left out, and one in which none aggregated is drawn as
    ▽ at its upper bound. Returns the Axes."""
    from heteroagg.analysis import capture_by_surface

    plt = _pyplot()
    rs = _as_list(results)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.0))
    for key, group in group_results(rs).items():
        t = capture_by_surface(group, bins, column)
        mid = np.sqrt(np.maximum(t["b_lo"].to_numpy(), 1e-3) * t["b_hi"].to_numpy())
        _draw_fractions(ax, mid, t, "o-", _label(key), min_encounters)
    ax.set_xscale("log")
    ax.set_yscale("log")
    which = "probe-accessible" if column == "phi_a_accessible" else "paper's darts"
    ax.set_xlabel(f"B fraction of the cluster surface ({which})")
    ax.set_ylabel("A monomers captured per encounter")
    ax.legend(fontsize=7)
    return ax
