"""`analysis.capture_fraction`: the aggregated fraction of cluster encounters with A monomers,
B monomers or clusters per strain bin, with its Wilson interval."""

import math

import numpy as np
import polars as pl
import pytest
from heteroagg.analysis import capture_fraction


def _events(rows):
    """rows: (strain, (P_i, n_A,i), (P_j, n_A,j), aggregated?)"""
    return pl.DataFrame({
        "strain": [float(r[0]) for r in rows],
        "size_i": [r[1][0] for r in rows], "n_a_i": [r[1][1] for r in rows],
        "size_j": [r[2][0] for r in rows], "n_a_j": [r[2][1] for r in rows],
        "outcome": ["aggregated" if r[3] else "missed" for r in rows]})


A, B = (1, 1), (1, 0)
AB, AAB, AAAB = (2, 1), (3, 2), (4, 3)
ROWS = [
    # [0, 10): A monomer + cluster 4 times (either order), 3 aggregated
    (1, A, AB, True), (2, AAB, A, True), (3, A, AAAB, True), (4, AB, A, False),
    # not counted for "A": monomer pairs, a B monomer, cluster + cluster
    (5, A, B, True), (6, A, A, False), (7, B, AB, True), (8, AB, AAB, False),
    # [10, 20): A + cluster twice, none aggregated; cluster + cluster once, aggregated
    (11, A, AAB, False), (12, AAAB, A, False), (13, AAB, AAAB, True),
    # outside the bins
    (25, A, AB, True),
]


def test_counts_per_bin_and_partner():
    ev = _events(ROWS)
    a = capture_fraction(ev, [0.0, 10.0, 20.0])
    assert a["encounters"].to_list() == [4, 2] and a["aggregated"].to_list() == [3, 0]
    assert a["fraction"].to_list() == [0.75, 0.0]
    assert a["strain_lo"].to_list() == [0.0, 10.0] and a["strain_hi"].to_list() == [10.0, 20.0]
    b = capture_fraction(ev, [0.0, 10.0, 20.0], "B")
    assert b["encounters"].to_list() == [1, 0] and b["aggregated"].to_list() == [1, 0]
    assert math.isnan(b["fraction"][1]) and math.isnan(b["high"][1])
    c = capture_fraction(ev, [0.0, 10.0, 20.0], "cluster")
    assert c["encounters"].to_list() == [1, 1] and c["aggregated"].to_list() == [0, 1]
    # the cluster's size: (3, 4) keeps A + AAB (either order) and AAB + AAAB (the larger, 4, out)
    a3 = capture_fraction(ev, [0.0, 10.0, 20.0], sizes=(3, 4))
    assert a3["encounters"].to_list() == [1, 1] and a3["aggregated"].to_list() == [1, 0]
    c4 = capture_fraction(ev, [0.0, 10.0, 20.0], "cluster", sizes=(4, None))
    assert c4["encounters"].to_list() == [0, 1]
    # a bin is [lo, hi): the encounter at exactly 10 opens the second bin
    edge = capture_fraction(_events([(10, A, AB, True)]), [0.0, 10.0, 20.0])
    assert edge["encounters"].to_list() == [0, 1]
    # ... and the last bin is closed: one at exactly 20 is in it, one just past it is not
    last = capture_fraction(_events([(20, A, AB, True), (20.000001, A, AB, True)]),
                            [0.0, 10.0, 20.0])
    assert last["encounters"].to_list() == [0, 1] and last["aggregated"].to_list() == [0, 1]


def test_wilson_interval():
    # k successes of n: the Wilson score interval (p + z²/2n ± z√(p(1−p)/n + z²/4n²))/(1 + z²/n)
    z = 1.96
    rows = [(1.0 + i, A, AB, i < 3) for i in range(4)]
    r = capture_fraction(_events(rows), [0.0, 10.0])
    n, p = 4, 0.75
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert r["low"][0] == pytest.approx(c - h, rel=1e-12)
    assert r["high"][0] == pytest.approx(c + h, rel=1e-12)
    # none of n: [0, z²/(n + z²)], the interval a normal approximation would collapse to a point
    rows = [(1.0 + i, A, AB, False) for i in range(10)]
    r = capture_fraction(_events(rows), [0.0, 20.0])
    assert r["low"][0] == 0.0
    assert r["high"][0] == pytest.approx(z * z / (10 + z * z), rel=1e-12)
    # all of n: [n/(n + z²), 1], with the upper end exactly 1
    rows = [(1.0 + i, A, AB, True) for i in range(10)]
    r = capture_fraction(_events(rows), [0.0, 20.0])
    assert r["high"][0] == 1.0 and r["low"][0] == pytest.approx(10 / (10 + z * z), rel=1e-12)
    # a plain mapping of arrays serves as well as a DataFrame
    ev = _events(ROWS)
    as_dict = {k: ev[k].to_numpy() for k in ev.columns}
    assert capture_fraction(as_dict, np.array([0.0, 10.0, 20.0])).equals(
        capture_fraction(ev, [0.0, 10.0, 20.0]))
    # realizations pooled: the counts add up per bin
    pooled = capture_fraction([ev, ev.head(4)], [0.0, 10.0, 20.0])
    assert pooled["encounters"].to_list() == [8, 2] and pooled["aggregated"].to_list() == [6, 0]


def test_capture_fraction_errors():
    ev = _events(ROWS)
    with pytest.raises(ValueError, match="partner"):
        capture_fraction(ev, [0.0, 10.0], "C")
    for bad in ([0.0], [10.0, 0.0], [0.0, float("nan")], [[0.0, 1.0]]):
        with pytest.raises(ValueError, match="bins"):
            capture_fraction(ev, bad)
    for bad in ((1, None), (3, 3), 3, (2.5, None)):
        with pytest.raises(ValueError, match="sizes"):
            capture_fraction(ev, [0.0, 10.0], sizes=bad)
    with pytest.raises(ValueError, match="z"):
        capture_fraction(ev, [0.0, 10.0], z=0.0)
    with pytest.raises(ValueError, match="events: missing column"):
        capture_fraction(ev.drop("n_a_j"), [0.0, 10.0])
    with pytest.raises(ValueError, match="events: an empty list"):
        capture_fraction([], [0.0, 10.0])
