"""`analysis.fractal_dimension`: P = k_f (R_g/a)^d_f fitted to clusters tables, against
clusters whose dimension is known: an exact power law, linear chains (d_f → 1) and the 3-D
Vicsek fractal (d_f = ln 7 / ln 3)."""

import math

import numpy as np
import polars as pl
import pytest
from heteroagg.analysis import fractal_dimension, radius_of_gyration


def table(sizes, r_g, snapshot=0, ids=None):
    n = len(sizes)
    return pl.DataFrame({"snapshot": [snapshot] * n,
                         "id": list(range(n)) if ids is None else ids,
                         "size": list(sizes), "r_g": [float(r) for r in r_g]})


def vicsek(generation):
    """Centres of the 3-D Vicsek fractal of touching unit spheres: each generation is seven
    copies of the previous one, at its centre and at ±L along each axis (L = 2·3^g)."""
    x = np.zeros((1, 3))
    for g in range(generation):
        shift = 2.0 * 3**g
        offsets = [np.zeros(3)] + [s * shift * e for e in np.eye(3) for s in (1, -1)]
        x = np.concatenate([x + o for o in offsets])
    return x


def test_exact_power_law():
    p = np.array([10, 20, 40, 80, 160])
    t = table(p, (p / 1.7) ** (1 / 2.5))
    f = fractal_dimension(t)
    assert f.d_f == pytest.approx(2.5, rel=1e-12) and f.k_f == pytest.approx(1.7, rel=1e-12)
    assert f.r_squared == pytest.approx(1.0, abs=1e-12)
    assert f.d_f_error == pytest.approx(0, abs=1e-9)
    assert f.clusters == 5 and f.p_range == (10, 160)
    # the size window
    g = fractal_dimension(t, p_min=20, p_max=80)
    assert g.clusters == 3 and g.p_range == (20, 80)


def test_linear_chains_tend_to_one():
    # touching spheres along a line: R_g² = (P² − 1)/3 a² + (3/5) a² (centres plus spheres)
    p = np.arange(50, 201, 10)
    chains = [np.column_stack([2.0 * np.arange(n), np.zeros(n), np.zeros(n)]) for n in p]
    r_g = [radius_of_gyration(c, 1.0, include_sphere_inertia=True) for c in chains]
    assert r_g[0] == pytest.approx(math.sqrt((50**2 - 1) / 3 + 0.6), rel=1e-12)
    f = fractal_dimension(table(p, r_g), p_min=50)
    # d ln R_g / d ln P = 1 + O(1/P²): at P ≥ 50 the slope is within 1e-3 of 1
    assert f.d_f == pytest.approx(1.0, abs=1e-3) and f.r_squared > 0.9999


def test_vicsek_fractal():
    p = [7**g for g in range(1, 5)]
    r_g = [radius_of_gyration(vicsek(g), 1.0, include_sphere_inertia=True) for g in range(1, 5)]
    # the recurrence R²(g+1) = R²(g) + (6/7) (2·3^g)², R²(0) = 3/5, as an independent reference
    r2 = [0.6]
    for g in range(4):
        r2.append(r2[-1] + 6 / 7 * (2 * 3**g) ** 2)
    assert np.allclose(r_g, np.sqrt(r2[1:]), rtol=1e-12)
    f = fractal_dimension(table(p, r_g), p_min=40)  # generations 2–4: 49, 343, 2401 spheres
    slope = np.polyfit(np.log(p[1:]), 0.5 * np.log(r2[2:]), 1)[0]
    assert f.d_f == pytest.approx(1 / slope, rel=1e-12)
    # the local slopes are 1.7748 and 1.7716 against the limit ln 7/ln 3 = 1.7712; the fit
    # over generations 2–4 is 1.7732, 2.0e-3 above it (finite size), within 3e-3
    assert f.d_f == pytest.approx(math.log(7) / math.log(3), abs=3e-3)
    # without the spheres' own inertia R_g is that of the centres alone
    c = fractal_dimension(table(p, r_g), p_min=40, include_sphere_inertia=False)
    centres = [radius_of_gyration(vicsek(g), 1.0) for g in range(2, 5)]
    assert 1 / c.d_f == pytest.approx(np.polyfit(np.log(p[1:]), np.log(centres), 1)[0],
                                      rel=1e-9)


def test_each_cluster_once_at_its_last_snapshot():
    p = np.array([10, 20, 40, 80])
    good = table(p, (p / 1.7) ** (1 / 2.5), snapshot=2)
    stale = table(p, 5 * np.ones(4), snapshot=1)   # the same ids, earlier and different
    both = pl.concat([good, stale])
    assert fractal_dimension(both).d_f == pytest.approx(2.5, rel=1e-12)
    assert fractal_dimension(both, last_only=False).clusters == 8
    # realizations pooled as a list; a mapping of arrays serves as a table
    f = fractal_dimension([good, {k: good[k].to_numpy() for k in good.columns}])
    assert f.clusters == 8 and f.d_f == pytest.approx(2.5, rel=1e-12)


def test_fractal_dimension_errors():
    t = table([10, 20], [2.0, 3.0])
    with pytest.raises(ValueError, match="at least 2 needed"):
        fractal_dimension(t, p_min=15)
    with pytest.raises(ValueError, match="p_max"):
        fractal_dimension(t, p_min=20, p_max=10)
    with pytest.raises(ValueError, match="sizes do not differ"):
        fractal_dimension(table([10, 10], [2.0, 3.0]))
    with pytest.raises(ValueError, match="does not grow"):
        fractal_dimension(table([10, 20], [3.0, 2.0]))
    with pytest.raises(ValueError, match="r_g must be finite"):
        fractal_dimension(table([10, 20], [0.0, 2.0]))
    with pytest.raises(ValueError, match="missing column"):
        fractal_dimension(t.drop("r_g"))
