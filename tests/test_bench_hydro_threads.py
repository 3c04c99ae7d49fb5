"""`python -m heteroagg.bench hydro-threads`: forced threads in the dense-algebra timing."""

import pytest
from heteroagg import _core
from heteroagg.bench import bench_dense_threads, main


def test_forced_threads_are_validated():
    assert _core.hydro_time_dense_algebra(10, threads=1) > 0
    assert _core.hydro_time_dense_algebra(10, threads=2) > 0
    with pytest.raises(ValueError, match="threads"):
        _core.hydro_time_dense_algebra(10, threads=0)


def test_threads_table(capsys):
    rows = bench_dense_threads([5, 20], repeats=5)
    assert [r[0] for r in rows] == [5, 20]
    assert all(ts > 0 and tp > 0 for _, ts, tp in rows)
    assert main(["hydro-threads", "--sizes", "5,10", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert "| 5 |" in out and "| 10 |" in out and "speed-up" in out
