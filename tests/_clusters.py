"""Constructed clusters with known structure, and brute-force reference implementations used by
the analysis tests (independent of the Rust code)."""

import numpy as np

A, B = 0, 1


def octahedron(a=1.0):
    """One B at the origin, six A at ±2a on the axes (all in contact with B)."""
    pos = [np.zeros(3)]
    for d in range(3):
        for s in (-1.0, 1.0):
            x = np.zeros(3)
            x[d] = 2.0 * a * s
            pos.append(x)
    return np.array(pos), np.array([B] + [A] * 6)


def icosahedron(a=1.0):
    """One B at the origin, twelve A at distance 2a on the icosahedron vertices."""
    g = (1.0 + 5**0.5) / 2.0
    v = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            v += [(0, s1, s2 * g), (s1, s2 * g, 0), (s2 * g, 0, s1)]
    v = np.array(v, dtype=float)
    v *= 2.0 * a / np.linalg.norm(v[0])
    return np.vstack([np.zeros(3), v]), np.array([B] + [A] * 12)


def random_cluster(n, seed, a=1.0, p_b=0.3, bond=0.9999):
    """Random aggregate grown by attaching spheres to random members (bond = centre distance
    / 2a, slightly < 1 like the simulation's overlapping bonds); no two spheres overlap more."""
    rng = np.random.default_rng(seed)
    pos = [np.zeros(3)]
    while len(pos) < n:
        i = rng.integers(len(pos))
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        c = pos[i] + 2.0 * a * bond * d
        if np.all(np.linalg.norm(np.array(pos) - c, axis=1) >= 2.0 * a * bond * 0.9999):
            pos.append(c)
    return np.array(pos), (rng.random(n) < p_b).astype(np.int64)


def brute_contacts(pos, a, gap):
    """Contact matrix by all pairs: |r_ij| − 2a ≤ gap."""
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    c = d - 2.0 * a <= gap
    np.fill_diagonal(c, False)
    return c


def brute_angles(pos, types, a, gap, center=B, ends=A):
    """θ = 2 asin(d/4a) for every centre and pair of contacting ends, sorted."""
    c = brute_contacts(pos, a, gap)
    out = []
    for i in np.flatnonzero(types == center):
        nb = [j for j in np.flatnonzero(c[i]) if types[j] == ends]
        for m, j in enumerate(nb):
            for k in nb[m + 1 :]:
                d = np.linalg.norm(pos[j] - pos[k])
                out.append(np.degrees(2.0 * np.arcsin(np.clip(d / (4.0 * a), -1, 1))))
    return np.sort(np.array(out))


def rotation_about_y(alpha):
    """Rows x', y', z' (view axis) of a rotation by ``alpha`` about y."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def raster_fraction(pos, types, a, rotation, r_hit, pixels):
    """Independent reference for one view: fraction of the covered area assigned to A, on a
    pixel grid over [−R, R]², R = max projected centre distance + r_hit. The pixel belongs to
    the particle with the largest z' + sqrt(r_hit² − ρ²) among those with ρ ≤ r_hit (r_hit = a:
    visible surface; r_hit = 2a: probe sphere of radius a lowered along −z'). Returns
    (phi_a, covered fraction of the square, R)."""
    v = (pos - pos.mean(axis=0)) @ np.asarray(rotation).T
    half = np.max(np.hypot(v[:, 0], v[:, 1])) + r_hit
    g = (np.arange(pixels) + 0.5) / pixels * 2.0 * half - half
    x, y = np.meshgrid(g, g, indexing="ij")
    best = np.full(x.shape, -np.inf)
    owner = np.full(x.shape, -1)
    for p in range(len(pos)):
        rho2 = (x - v[p, 0]) ** 2 + (y - v[p, 1]) ** 2
        h = np.where(rho2 <= r_hit**2, v[p, 2] + np.sqrt(np.maximum(r_hit**2 - rho2, 0)), -np.inf)
        better = h > best
        best[better] = h[better]
        owner[better] = p
    hit = owner >= 0
    phi = np.mean(types[owner[hit]] == A)
    return phi, hit.mean(), half


def lens_area(s, r=1.0):
    """Overlap area of two discs of radius r at centre distance s (0 ≤ s ≤ 2r)."""
    return 2.0 * r**2 * np.arccos(s / (2.0 * r)) - 0.5 * s * np.sqrt(4.0 * r**2 - s**2)
