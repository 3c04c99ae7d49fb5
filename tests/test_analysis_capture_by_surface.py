"""`analysis.capture_by_surface`: A-monomer capture against the B fraction of the cluster's
surface, each encounter matched to its cluster's latest earlier snapshot."""

import math
from types import SimpleNamespace

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from heteroagg.analysis import capture_by_surface

A, B = (1, 1), (1, 0)


def result(events, snapshots):
    """events: (encounter, (P_i, n_A,i, id_i), (P_j, n_A,j, id_j), aggregated?);
    snapshots: (encounter, id, size, phi_a_accessible)."""
    ev = pl.DataFrame({
        "encounter": [e[0] for e in events],
        "size_i": [e[1][0] for e in events], "n_a_i": [e[1][1] for e in events],
        "id_i": [e[1][2] for e in events],
        "size_j": [e[2][0] for e in events], "n_a_j": [e[2][1] for e in events],
        "id_j": [e[2][2] for e in events],
        "outcome": ["aggregated" if e[3] else "missed" for e in events]},
        schema_overrides={"id_i": pl.UInt64, "id_j": pl.UInt64, "size_i": pl.UInt64,
                          "size_j": pl.UInt64})
    cl = pl.DataFrame({"encounter": [c[0] for c in snapshots], "id": [c[1] for c in snapshots],
                       "size": [c[2] for c in snapshots],
                       "phi_a_accessible": [c[3] for c in snapshots],
                       "phi_a": [c[3] for c in snapshots]},
                      schema_overrides={"id": pl.UInt64, "size": pl.UInt64})
    return SimpleNamespace(events=ev, clusters=cl)


def test_matching_and_bins():
    snaps = [(5, 100, 3, 0.9),    # id 100: 10 % B exposed, seen from encounter 5 on
             (10, 100, 3, 0.6),   # ... 40 % from encounter 10 on
             (5, 101, 4, 0.97)]   # id 101: 3 % B
    events = [
        (4, (1, 1, 7), (3, 2, 100), True),    # before any snapshot of 100: left out
        (5, (3, 2, 100), (1, 1, 8), True),    # the snapshot at 5 counts (taken after 5 done)
        (7, (1, 1, 9), (3, 2, 100), False),   # 0.1
        (10, (1, 1, 11), (3, 2, 100), True),  # 0.4
        (12, (1, 1, 12), (4, 3, 101), False),  # 0.03
        (13, (1, 0, 13), (4, 3, 101), True),  # a B monomer: left out
        (14, (1, 1, 14), (5, 4, 101), True),  # size differs from the snapshot's: left out
    ]
    t = capture_by_surface(result(events, snaps), bins=[0.0, 0.05, 0.2, 0.5, 1.0])
    assert t["encounters"].to_list() == [1, 2, 1, 0]
    assert t["aggregated"].to_list() == [0, 1, 1, 0]
    assert t["fraction"][1] == 0.5 and math.isnan(t["fraction"][3])
    assert t["mean_size"].to_list()[:3] == [4.0, 3.0, 3.0]
    # pooled realizations add up; the B fraction 1 falls in the last bin
    full_b = result([(5, (1, 1, 7), (2, 1, 100), True)], [(5, 100, 2, 0.0)])
    t2 = capture_by_surface([result(events, snaps), full_b], bins=[0.0, 0.05, 0.2, 0.5, 1.0])
    assert t2["encounters"].to_list() == [1, 2, 1, 1]


def test_on_a_run_every_matched_encounter_has_an_earlier_snapshot():
    cfg = ha.SimulationConfig(x_a=0.85, n_particles=200, strain_end=4e3,
                              encounter_model="ballistic", snapshot_every=5,
                              surface_orientations=2, surface_darts=100)
    r = ha.Simulation(cfg).run()
    t = capture_by_surface(r, bins=[0.0, 1.0])
    # ballistic: every encounter aggregates
    assert t["encounters"][0] > 0 and t["aggregated"][0] == t["encounters"][0]
    # an independent count: A-monomer + cluster encounters after their cluster's first
    # snapshot (merged clusters get new ids, so a snapshotted id has not grown since)
    first = r.clusters.group_by("id").agg(pl.col("encounter").min().alias("first"))
    seen = dict(zip(first["id"].to_list(), first["first"].to_list(), strict=True))
    n = 0
    for e in r.events.iter_rows(named=True):
        for m, c in (("i", "j"), ("j", "i")):
            if e[f"size_{m}"] == 1 and e[f"n_a_{m}"] == 1 and e[f"size_{c}"] >= 2:
                cid = e[f"id_{c}"]
                if cid in seen and seen[cid] <= e["encounter"]:
                    n += 1
    assert t["encounters"][0] == n


def test_capture_by_surface_errors():
    r = result([(5, (1, 1, 7), (2, 1, 100), True)], [(5, 100, 2, 0.5)])
    for bad in ([0.0], [0.5, 0.2], [-0.1, 1.0], [0.0, 1.5]):
        with pytest.raises(ValueError, match="bins"):
            capture_by_surface(r, bins=bad)
    with pytest.raises(ValueError, match="column"):
        capture_by_surface(r, column="n_c_minority_x")
    with pytest.raises(ValueError, match="results"):
        capture_by_surface([])
    assert np.isnan(capture_by_surface(r, bins=[0.0, 0.1])["fraction"][0])
