"""Export cluster structures and trajectories for visualisation (GSD and extended XYZ, both read
by OVITO).

A *frame* is ``(positions, types)`` or ``(positions, types, step)``, or a mapping with keys
``positions``, ``types`` and optionally ``step``; positions (N, 3) in the unit of ``radius``
(SI metres from the simulation, or radii), types 0 = A, 1 = B. Write one frame per cluster
(:func:`frames_from_particles`) or one per trajectory step. With ``in_radii=True`` positions are
divided by ``radius`` so that the files are in units of the particle radius (diameter 2).

All frames share one cubic box, centred on the midpoint of the bounding box of all frames and
large enough to hold every sphere with a margin of one diameter. GSD boxes are centred at the
origin, so GSD positions are shifted by that common centre; the XYZ files keep the positions as
given and record the box corner in ``Origin``. Files are written atomically (temporary file in the
same folder, then ``os.replace``), so an existing file is never left half written.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import polars as pl

from heteroagg.analysis import _positions, _positive, _types

__all__ = ["TYPE_NAMES", "frames_from_particles", "write_gsd", "write_xyz"]

TYPE_NAMES = ("A", "B")


def _frames(frames) -> list[tuple[np.ndarray, np.ndarray, int]]:
    if isinstance(frames, (Mapping, np.ndarray)) or not isinstance(frames, Iterable):
        raise ValueError("frames: expected a sequence of frames (positions, types[, step])")
    out = []
    for i, fr in enumerate(frames):
        if isinstance(fr, Mapping):
            if "positions" not in fr or "types" not in fr:
                raise ValueError(f"frames: frame {i} lacks 'positions' or 'types'")
            pos, typ, step = fr["positions"], fr["types"], fr.get("step", i)
        else:
            try:
                parts = tuple(fr)
            except TypeError:
                raise ValueError(f"frames: frame {i} is not (positions, types[, step])") from None
            if len(parts) not in (2, 3):
                raise ValueError(f"frames: frame {i} is not (positions, types[, step])")
            pos, typ, step = parts[0], parts[1], parts[2] if len(parts) == 3 else i
        p = _positions(pos, name=f"frames[{i}] positions")
        t = _types(typ, p.shape[0], name=f"frames[{i}] types")
        if isinstance(step, bool) or not isinstance(step, (int, np.integer)) or step < 0:
            raise ValueError(f"frames: frame {i} step must be a non-negative integer")
        out.append((p, t, int(step)))
    if not out:
        raise ValueError("frames: no frame given")
    return out


def _box(frames, radius: float) -> tuple[np.ndarray, float]:
    """Common centre and cubic box side L for all frames."""
    pts = [p for p, _, _ in frames if p.shape[0]]
    if not pts:
        return np.zeros(3), 4.0 * radius
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    return 0.5 * (lo + hi), float(np.max(hi - lo) + 4.0 * radius)


def _prepare(frames, radius, in_radii):
    a = _positive(radius, "radius")
    fr = _frames(frames)
    if in_radii:
        fr = [(p / a, t, s) for p, t, s in fr]
        a = 1.0
    centre, side = _box(fr, a)
    return fr, a, centre, side


def _atomic_write(path, suffix: str, writer) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    try:
        writer(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_gsd(path, frames, radius=1.0, *, in_radii: bool = False) -> Path:
    """Write frames to a GSD (HOOMD schema) file: types "A"/"B", ``particles.diameter`` = 2a,
    a cubic box holding every frame, ``configuration.step`` = the frame's step.

    Needs the optional ``gsd`` package (``pip install heteroagg[export]``).
    """
    try:
        import gsd.hoomd
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "write_gsd needs the gsd package: pip install 'heteroagg[export]'"
        ) from exc
    fr, a, centre, side = _prepare(frames, radius, in_radii)

    def writer(tmp):
        with gsd.hoomd.open(tmp, mode="w") as f:
            for pos, typ, step in fr:
                frame = gsd.hoomd.Frame()
                frame.configuration.step = step
                frame.configuration.box = [side, side, side, 0.0, 0.0, 0.0]
                frame.particles.N = pos.shape[0]
                frame.particles.types = list(TYPE_NAMES)
                frame.particles.typeid = typ.astype(np.uint32)
                frame.particles.position = (pos - centre).astype(np.float32)
                frame.particles.diameter = np.full(pos.shape[0], 2.0 * a, dtype=np.float32)
                f.append(frame)

    return _atomic_write(path, ".gsd", writer)


def write_xyz(path, frames, radius=1.0, *, in_radii: bool = False) -> Path:
    """Write frames to an extended XYZ file (OVITO, ASE): per frame the particle count, then
    ``Lattice="L 0 0 0 L 0 0 0 L" Origin="x y z" Properties=species:S:1:pos:R:3:radius:R:1
    Step=s pbc="F F F"``, then one line ``A|B x y z a`` per particle."""
    fr, a, centre, side = _prepare(frames, radius, in_radii)
    origin = centre - 0.5 * side
    lattice = f"{side:.10g} 0 0 0 {side:.10g} 0 0 0 {side:.10g}"
    org = " ".join(f"{v:.10g}" for v in origin)

    def writer(tmp):
        with open(tmp, "w", encoding="ascii") as f:
            for pos, typ, step in fr:
                f.write(f"{pos.shape[0]}\n")
                f.write(
                    f'Lattice="{lattice}" Origin="{org}" '
                    "Properties=species:S:1:pos:R:3:radius:R:1 "
                    f'Step={step} pbc="F F F"\n'
                )
                for (x, y, z), t in zip(pos, typ, strict=True):
                    f.write(f"{TYPE_NAMES[t]} {x:.10g} {y:.10g} {z:.10g} {a:.10g}\n")

    return _atomic_write(path, ".xyz", writer)


def frames_from_particles(
    particles: pl.DataFrame, *, centre: bool = True, min_size: int = 1
) -> list[dict]:
    """One frame per (snapshot, aggregate) of a particles table with columns
    (snapshot, aggregate, type, x, y, z), sorted by them; ``step`` is the frame index.
    With ``centre=True`` each cluster is moved to its centre of mass (side-by-side viewing)."""
    if not isinstance(particles, pl.DataFrame):
        raise ValueError("particles: expected a polars DataFrame")
    need = ("snapshot", "aggregate", "type", "x", "y", "z")
    missing = [c for c in need if c not in particles.columns]
    if missing:
        raise ValueError(f"particles: missing columns {missing}")
    frames = []
    df = particles.with_row_index("_row").sort(["snapshot", "aggregate", "_row"])
    for (_snap, _agg), g in df.group_by(["snapshot", "aggregate"], maintain_order=True):
        if g.height < min_size:
            continue
        pos = g.select("x", "y", "z").to_numpy().astype(np.float64)
        if centre:
            pos = pos - pos.mean(axis=0)
        frames.append({"positions": pos, "types": g["type"].to_numpy(), "step": len(frames)})
    return frames
