"""GSD and extended-XYZ export: read back (gsd.hoomd, and a small XYZ parser here) and compare
with what was written; atomic replacement of existing files."""

import shlex
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from _clusters import octahedron, random_cluster
from heteroagg import export


def _frames():
    p1, t1 = octahedron()
    p2, t2 = random_cluster(20, 4)
    return [(p1 * 1e-6, t1), {"positions": p2 * 1e-6 + 5e-6, "types": t2, "step": 100}]


def parse_xyz(path):
    """Minimal extended-XYZ reader: list of (header dict, species, positions, radii)."""
    lines = Path(path).read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n = int(lines[i])
        header = dict(kv.split("=", 1) for kv in shlex.split(lines[i + 1]))
        rows = [lines[i + 2 + k].split() for k in range(n)]
        species = [r[0] for r in rows]
        pos = np.array([[float(v) for v in r[1:4]] for r in rows]).reshape(n, 3)
        rad = np.array([float(r[4]) for r in rows])
        frames.append((header, species, pos, rad))
        i += 2 + n
    return frames


def test_xyz_roundtrip(tmp_path):
    frames = _frames()
    path = export.write_xyz(tmp_path / "c.xyz", frames, radius=1e-6)
    back = parse_xyz(path)
    assert len(back) == 2
    allpos = np.concatenate([frames[0][0], frames[1]["positions"]])
    for (hdr, species, pos, rad), want_pos, want_t, step in zip(
        back,
        [frames[0][0], frames[1]["positions"]],
        [frames[0][1], frames[1]["types"]],
        [0, 100],
        strict=True,
    ):
        assert hdr["Properties"] == "species:S:1:pos:R:3:radius:R:1"
        assert int(hdr["Step"]) == step
        assert species == ["AB"[t] for t in want_t]
        np.testing.assert_allclose(pos, want_pos, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(rad, 1e-6, rtol=1e-9)
        lat = np.array(hdr["Lattice"].split(), dtype=float).reshape(3, 3)
        side = lat[0, 0]
        np.testing.assert_allclose(lat, side * np.eye(3))
        origin = np.array(hdr["Origin"].split(), dtype=float)
        # Every sphere lies inside the box.
        assert np.all(allpos - 1e-6 >= origin - 1e-15)
        assert np.all(allpos + 1e-6 <= origin + side + 1e-15)


def test_gsd_roundtrip(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd")
    frames = _frames()
    path = export.write_gsd(tmp_path / "c.gsd", frames, radius=1e-6, in_radii=True)
    with gsd_hoomd.open(str(path), "r") as f:
        assert len(f) == 2
        got = list(f)
    want = [(frames[0][0], frames[0][1], 0), (frames[1]["positions"], frames[1]["types"], 100)]
    shifts = []
    for fr, (pos, t, step) in zip(got, want, strict=True):
        assert fr.configuration.step == step
        assert fr.particles.types == ["A", "B"]
        assert fr.particles.N == len(t)
        np.testing.assert_array_equal(fr.particles.typeid, t)
        np.testing.assert_allclose(fr.particles.diameter, 2.0)  # in radii
        box = np.asarray(fr.configuration.box)
        assert box[0] == box[1] == box[2] and np.all(box[3:] == 0)
        # Positions in radii, shifted by one common offset, inside the box with the spheres.
        d = fr.particles.position.astype(float) - pos / 1e-6
        np.testing.assert_allclose(d, d[0] + 0 * d, atol=1e-4)
        shifts.append(d[0])
        assert np.all(np.abs(fr.particles.position) + 1.0 <= box[0] / 2)
    np.testing.assert_allclose(shifts[0], shifts[1], atol=1e-4)


def test_gsd_si_units(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd")
    pos, t = octahedron()
    path = export.write_gsd(tmp_path / "si.gsd", [(pos * 5e-7, t)], radius=5e-7)
    with gsd_hoomd.open(str(path), "r") as f:
        fr = f[0]
    np.testing.assert_allclose(fr.particles.diameter, 1e-6, rtol=1e-6)
    np.testing.assert_allclose(fr.particles.position, pos * 5e-7, rtol=1e-6, atol=1e-12)


def test_atomic_replacement(tmp_path):
    path = tmp_path / "keep.xyz"
    export.write_xyz(path, _frames())
    before = path.read_text()
    bad = [(np.array([[0.0, 0.0, np.nan]]), [0])]
    with pytest.raises(ValueError, match="positions"):
        export.write_xyz(path, bad)
    with pytest.raises(ValueError, match="types"):
        export.write_xyz(path, [(np.zeros((1, 3)), [2])])
    with pytest.raises(ValueError, match="radius"):
        export.write_xyz(path, _frames(), radius=0)
    with pytest.raises(ValueError, match="frames"):
        export.write_xyz(path, [])
    assert path.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.xyz"]


def test_frames_from_particles(tmp_path):
    p1, t1 = octahedron()
    p2, t2 = random_cluster(9, 1)
    df = pl.DataFrame(
        {
            "snapshot": [1] * 7 + [0] * 9,
            "aggregate": [2] * 7 + [5] * 9,
            "type": np.r_[t1, t2],
            "x": np.r_[p1[:, 0] + 3, p2[:, 0]],
            "y": np.r_[p1[:, 1], p2[:, 1]],
            "z": np.r_[p1[:, 2], p2[:, 2]],
        }
    )
    frames = export.frames_from_particles(df)
    assert [len(f["types"]) for f in frames] == [9, 7]  # sorted by snapshot
    np.testing.assert_allclose(frames[1]["positions"], p1 - p1.mean(axis=0), atol=1e-12)
    back = parse_xyz(export.write_xyz(tmp_path / "f.xyz", frames))
    assert [h["Step"] for h, *_ in back] == ["0", "1"]
