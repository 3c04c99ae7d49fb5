"""Cluster renderings (paper Fig 7): 3-D spheres coloured by type and the projected "berry"
picture with φ_A. Positions and ``radius`` in any common unit; types 0 = A, 1 = B."""

from __future__ import annotations

import numpy as np

from heteroagg._mpl import pyplot
from heteroagg.analysis import _cluster, surface_composition

__all__ = ["TYPE_COLORS", "plot_cluster_3d", "plot_cluster_projection", "project_cluster"]

#: Face colours of A (majority) and B (minority) particles.
TYPE_COLORS = ("#3b75af", "#d1493f")


def _rotation(rotation) -> np.ndarray:
    if rotation is None:
        return np.eye(3)
    q = np.asarray(rotation, dtype=float)
    if (
        q.shape != (3, 3)
        or not np.all(np.isfinite(q))
        or not np.allclose(q @ q.T, np.eye(3), atol=1e-9)
    ):
        raise ValueError("rotation: expected an orthonormal 3x3 matrix")
    return q


def project_cluster(positions, rotation=None) -> np.ndarray:
    """Coordinates (x', y', z') of the centres relative to the centre of mass in the view frame
    of ``rotation`` (rows x', y', view axis z'; the viewer sits at +z'), shape (N, 3) — the
    same convention as :func:`heteroagg.analysis.surface_counts`."""
    pos = np.asarray(positions, dtype=float)
    return (pos - pos.mean(axis=0)) @ _rotation(rotation).T


def plot_cluster_projection(
    positions,
    types,
    radius,
    ax=None,
    rotation=None,
    phi_a: float | None = None,
    orientations: int = 100,
    darts: int = 100_000,
    seed: int = 0,
    title: bool = True,
):
    """Projected "berry" picture: the discs of the cluster seen along the view axis of
    ``rotation`` (default: along −z), drawn back to front so the front-most particle covers the
    others, as the dart method sees it. The title gives P and φ_A (paper's dart method, averaged
    over ``orientations`` random views unless ``phi_a`` is given). Returns the axes."""
    plt = pyplot()
    from matplotlib.patches import Circle

    pos, t, a = _cluster(positions, types, radius, allow_empty=False)
    view = project_cluster(pos, rotation)
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    order = np.argsort(view[:, 2], kind="stable")  # back (small z') first
    for rank, i in enumerate(order):
        ax.add_patch(
            Circle(
                (view[i, 0], view[i, 1]),
                a,
                facecolor=TYPE_COLORS[t[i]],
                edgecolor="black",
                linewidth=0.5,
                zorder=rank + 1,
            )
        )
    half = float(np.max(np.hypot(view[:, 0], view[:, 1]))) + a
    ax.set_xlim(-1.05 * half, 1.05 * half)
    ax.set_ylim(-1.05 * half, 1.05 * half)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        if phi_a is None:
            phi_a = surface_composition(
                pos, t, a, "paper", orientations=orientations, darts=darts, seed=seed
            )
        ax.set_title(f"P = {len(pos)},  $\\phi_A$ = {phi_a:.2f}")
    return ax


def plot_cluster_3d(
    positions, types, radius, ax=None, style: str = "surface", resolution: int = 14
):
    """3-D rendering of the cluster, spheres coloured by type (A blue, B red).

    ``style="surface"`` draws shaded sphere surfaces (``resolution`` mesh lines per sphere);
    ``style="scatter"`` draws markers scaled to the sphere diameter (fast, for large clusters).
    Returns the 3-D axes."""
    plt = pyplot()

    pos, t, a = _cluster(positions, types, radius, allow_empty=False)
    if style not in ("surface", "scatter"):
        raise ValueError(f"style: expected 'surface' or 'scatter', got {style!r}")
    if isinstance(resolution, bool) or not isinstance(resolution, int) or resolution < 4:
        raise ValueError(f"resolution: must be an integer >= 4, got {resolution!r}")
    if ax is None:
        fig = plt.figure(figsize=(4, 4))
        ax = fig.add_subplot(projection="3d")
    c = pos.mean(axis=0)
    half = float(np.max(np.abs(pos - c))) + a
    if style == "surface":
        u = np.linspace(0.0, 2.0 * np.pi, resolution)
        v = np.linspace(0.0, np.pi, resolution // 2 + 1)
        sx = a * np.outer(np.cos(u), np.sin(v))
        sy = a * np.outer(np.sin(u), np.sin(v))
        sz = a * np.outer(np.ones_like(u), np.cos(v))
        for p, ti in zip(pos, t, strict=True):
            ax.plot_surface(
                sx + p[0],
                sy + p[1],
                sz + p[2],
                color=TYPE_COLORS[ti],
                shade=True,
                linewidth=0,
                antialiased=False,
            )
    else:
        fig = ax.get_figure()
        width_pt = fig.get_figwidth() * 72.0 * ax.get_position().width
        diam_pt = 2.0 * a * width_pt / (2.0 * half) * 0.7  # 3-D axes shrink the data box
        ax.scatter(
            pos[:, 0],
            pos[:, 1],
            pos[:, 2],
            s=diam_pt**2,
            c=[TYPE_COLORS[ti] for ti in t],
            edgecolors="black",
            linewidths=0.3,
            depthshade=True,
        )
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_zlim(c[2] - half, c[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=1.3)
    ax.set_axis_off()
    return ax
