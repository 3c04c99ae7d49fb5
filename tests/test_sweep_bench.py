"""Smoke test of the sweep benchmark (tiny runs, one worker, no Dask)."""

from heteroagg.bench.sweep import _format_rows, bench_sweep


def test_bench_sweep_rows():
    rows = bench_sweep(n_runs=2, workers=1, n_particles=20, strain_end=2e4, repeats=1,
                       dask=False)
    assert len(rows) == 4
    assert all(r["seconds"] == r["seconds"] for r in rows)  # not NaN
    assert rows[0]["seconds"] > 0 and rows[0]["engine_cpu"] > 0
    assert 0 < rows[2]["efficiency"] < 10
    table = _format_rows(rows)
    assert table.count("\n") == len(rows) + 1
