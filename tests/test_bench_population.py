"""Size-class statistics of the population benchmark (python/heteroagg/bench.py)."""

import numpy as np
import polars as pl
from heteroagg.bench.population import SIZE_CLASSES, _plateau, encounter_cost_by_size


def test_encounter_cost_by_size_classes():
    # sizes chosen so each class gets a known set of wall times
    size_i = [1, 1, 2, 3, 5, 10, 30, 40]
    size_j = [1, 1, 1, 3, 5, 10, 1, 30]
    wall = [0.1, 0.3, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
    outcome = ["aggregated", "missed", "missed", "aggregated", "missed", "missed", "missed",
               "aggregated"]
    ev = pl.DataFrame({"size_i": size_i, "size_j": size_j, "wall_time": wall,
                       "outcome": outcome})
    rows = {r["class"]: r for r in encounter_cost_by_size(ev)}
    assert len(rows) == len(SIZE_CLASSES)
    assert rows["2"]["count"] == 2 and np.isclose(rows["2"]["median_s"], 0.2)
    assert np.isclose(rows["2"]["per_hour_median"], 3600 / 0.2)
    assert rows["2"]["aggregated_fraction"] == 0.5
    assert rows["3–5"]["count"] == 1 and rows["3–5"]["median_s"] == 1.0
    assert rows["6–10"]["count"] == 2 and np.isclose(rows["6–10"]["mean_s"], 3.0)
    assert rows["11–20"]["count"] == 1 and rows["11–20"]["median_s"] == 8.0
    assert rows["21–50"]["count"] == 1 and rows["21–50"]["median_s"] == 16.0
    assert rows["> 50"]["count"] == 1 and rows["> 50"]["aggregated_fraction"] == 1.0
    assert sum(r["count"] for r in rows.values()) == ev.height
    # with CPU times recorded they are the cost: the P = 2 pair was paused (wall 0.3 s, CPU
    # 0.1 s); NaN (an encounter from an old checkpoint) falls back to its wall time
    cpu = [0.1, 0.1, np.nan, 1.0, 3.0, 2.0, 16.0, 32.0]
    rows = {r["class"]: r for r in encounter_cost_by_size(ev.with_columns(
        pl.Series("cpu_time", cpu)))}
    assert np.isclose(rows["2"]["median_s"], 0.1) and rows["3–5"]["median_s"] == 1.0
    assert np.isclose(rows["6–10"]["mean_s"], 2.0)


def test_plateau_detection():
    s = np.linspace(0, 1e4, 30)
    linear = pl.DataFrame({"strain": s, "mean_size": 1 + 1e-4 * s})
    assert _plateau(linear)["levelled_off"] is False
    assert _plateau(linear)["plateau_onset_strain"] is None
    sat = pl.DataFrame({"strain": s, "mean_size": 3 - 2 * np.exp(-s / 1e3)})
    out = _plateau(sat)
    assert out["levelled_off"] is True
    # rate down to 0.1 of its peak near τ ln 10 ≈ 2300 (samples every 345, window 1000)
    assert 2000 < out["plateau_onset_strain"] < 3500
    # wall time up to the onset: the events with strain ≤ onset
    ev = pl.DataFrame({"strain": s, "wall_time": np.ones_like(s)})
    expect = float((s <= out["plateau_onset_strain"]).sum())
    assert _plateau(sat, ev)["wall_s_to_plateau"] == expect
