"""`python -m heteroagg.bench tolerance`: the Kabsch deviation and the tolerance table."""

import heteroagg as ha
import numpy as np
import pytest
from heteroagg.bench import main
from heteroagg.bench.tolerance import bench_tolerance, largest_cluster, superposed_deviation


def _rotation(seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def test_superposed_deviation():
    p = np.random.default_rng(1).normal(size=(12, 3))
    q = p @ _rotation(2).T + [3.0, -1.0, 0.5]
    assert np.max(superposed_deviation(p, q)) < 1e-12
    # one particle moved by 0.1 along the line through the centroid, at distance r from
    # it: with the superposition the deviations are those of the best fit, at most 0.1
    q2 = q.copy()
    q2[0] += 0.1 * (q2[0] - q2.mean(0)) / np.linalg.norm(q2[0] - q2.mean(0))
    d = superposed_deviation(p, q2)
    assert 0.0 < d.max() <= 0.1 + 1e-12
    with pytest.raises(ValueError, match="same shape"):
        superposed_deviation(p, q[:5])


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("tol")
    cfg = ha.SimulationConfig(x_a=0.5, n_particles=20, seed=3, max_encounters=6, strain_end=1e5,
                              snapshot_every=1, surface_orientations=2, surface_darts=100)
    res = ha.Simulation(cfg).run()
    res.write_parquet(d)
    return d, res


def test_bench_tolerance_table(run_dir, capsys):
    d, res = run_dir
    x, types, params, cid, size = largest_cluster(str(d))
    last = res.particles.filter(res.particles["snapshot"] == res.particles["snapshot"].max())
    assert size == last.group_by("id").len()["len"].max() >= 2
    assert np.allclose(x.mean(0), 0.0, atol=1e-12) and len(types) == size
    out = bench_tolerance(str(d), (4e-4, 1e-4, 1.6e-3), offset=(1.0, 2.0), strain=5.0)
    rows = out["rows"]
    assert [r["tol"] for r in rows] == [1e-4, 4e-4, 1.6e-3]
    # the reference is the tightest tolerance: no deviation from itself
    assert rows[0]["max_dev"] == rows[0]["rms_dev"] == 0.0
    assert rows[0]["shape_max_dev"] < 1e-12  # the superposition of a set on itself, to rounding
    # every run stops at the same strain, as a timeout, and looser runs take fewer steps (at
    # 1.6e-3 this small cluster has step rejections, so the last two need not be ordered)
    assert all(r["outcome"] == "timeout" for r in rows)
    steps = [r["steps"] for r in rows]
    assert steps[0] > max(steps[1:]), steps
    assert 0.0 < rows[1]["max_dev"] and 0.0 < rows[2]["max_dev"] < 0.1
    text = capsys.readouterr().out
    assert f"cluster {cid} (P = {size}" in text and "| 0.0016 | timeout |" in text
    # the command line
    assert main(["tolerance", str(d), "--tolerances", "1e-4", "4e-4", "--strain", "2"]) == 0
    with pytest.raises(ValueError, match="at least two"):
        bench_tolerance(str(d), (1e-4,))
    with pytest.raises(ValueError, match="offset"):
        bench_tolerance(str(d), (1e-4, 4e-4), offset=(1.0, 0.0))
