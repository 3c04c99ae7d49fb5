"""Bad input to the analysis functions raises ValueError naming the argument."""

import numpy as np
import polars as pl
import pytest
from _clusters import octahedron
from heteroagg import analysis as an

POS, TYP = octahedron()


def _nan_positions():
    p = POS.copy()
    p[2, 1] = np.nan
    return p


@pytest.mark.parametrize(
    "fn",
    [
        an.coordination_numbers,
        an.minority_coordination,
        an.three_particle_angles,
        an.surface_composition,
        an.surface_counts,
    ],
)
@pytest.mark.parametrize(
    "args, field",
    [
        ((_nan_positions(), TYP, 1.0), "positions"),
        ((POS[:, :2], TYP, 1.0), "positions"),
        ((POS, TYP[:-1], 1.0), "types"),
        ((POS, np.r_[TYP[:-1], 2], 1.0), "types"),
        ((POS, TYP.astype(float) + 0.5, 1.0), "types"),
        ((POS, np.array(["A"] * 7), 1.0), "types"),
        ((POS, TYP, 0.0), "radius"),
        ((POS, TYP, -1.0), "radius"),
        ((POS, TYP, np.nan), "radius"),
    ],
)
def test_cluster_arguments(fn, args, field):
    with pytest.raises(ValueError, match=field):
        fn(*args)


def test_other_arguments():
    with pytest.raises(ValueError, match="contact_gap"):
        an.coordination_numbers(POS, TYP, 1.0, contact_gap=-2.0)
    with pytest.raises(ValueError, match="contact_gap"):
        an.three_particle_angles(POS, TYP, 1.0, contact_gap=np.inf)
    with pytest.raises(ValueError, match="center"):
        an.three_particle_angles(POS, TYP, 1.0, center=2)
    with pytest.raises(ValueError, match="ends"):
        an.three_particle_angles(POS, TYP, 1.0, ends=-1)
    with pytest.raises(ValueError, match="method"):
        an.surface_composition(POS, TYP, 1.0, method="exact")
    with pytest.raises(ValueError, match="darts"):
        an.surface_composition(POS, TYP, 1.0, darts=0)
    with pytest.raises(ValueError, match="orientations"):
        an.surface_composition(POS, TYP, 1.0, orientations=0)
    with pytest.raises(ValueError, match="seed"):
        an.surface_composition(POS, TYP, 1.0, seed=-1)
    with pytest.raises(ValueError, match="positions"):
        an.surface_composition(np.zeros((0, 3)), np.zeros(0, int), 1.0)
    with pytest.raises(ValueError, match="rotations"):
        an.surface_counts(POS, TYP, 1.0, rotations=np.ones((1, 3, 3)))
    with pytest.raises(ValueError, match="rotations"):
        an.surface_counts(POS, TYP, 1.0, rotations=np.ones((2, 2)))
    with pytest.raises(ValueError, match="positions"):
        an.outer_radius(np.zeros((0, 3)), 1.0)
    with pytest.raises(ValueError, match="radius"):
        an.radius_of_gyration(POS, radius=0.0)
    with pytest.raises(ValueError, match="positions"):
        an.radius_of_gyration(_nan_positions())


def test_analyse_clusters_arguments():
    df = pl.DataFrame(
        {"snapshot": [0] * 7, "aggregate": [0] * 7, "type": TYP, "x": POS[:, 0], "y": POS[:, 1]}
    )
    with pytest.raises(ValueError, match="particles"):
        an.analyse_clusters(df, 1.0)
    df = df.with_columns(z=pl.Series(POS[:, 2]))
    with pytest.raises(ValueError, match="particles"):
        an.analyse_clusters({"x": 1}, 1.0)
    with pytest.raises(ValueError, match="radius"):
        an.analyse_clusters(df, -1.0)
    with pytest.raises(ValueError, match="method"):
        an.analyse_clusters(df, 1.0, methods=("paper", "nope"))
    with pytest.raises(ValueError, match="particles"):
        an.analyse_clusters(df.with_columns(type=pl.lit(3)), 1.0)
    with pytest.raises(ValueError, match="particles"):
        an.analyse_clusters(df.with_columns(x=pl.lit(float("nan"))), 1.0)
    with pytest.raises(ValueError, match="particles"):
        an.analyse_clusters(df.with_columns(type=pl.lit("C")), 1.0)
