"""Anisotropic meshing: anigeo (geodesic Delaunay refinement) against gmsh's BAMG.

Run ``python benchmarks/meshing.py [--n 401] [--cases abcd]``. Both meshers get
the same unit square (in ``(x, y) = (j, i) · spacing`` coordinates) and the same
metric; their meshes are measured with the same analytic metric (docs/design.md,
Meshing) and printed side by side, with triangle counts against the ideal
count ``∫ sqrt(det M) / (√3/4)`` and the time ratio anigeo / gmsh from this run.

gmsh (PyPI ``gmsh``, the optional ``bench`` extra) runs with
``Mesh.Algorithm = 7`` (BAMG) and a ``MathEvalAniso`` background field, with
size extension from the boundary, points and curvature off and BAMG's
smoothing ratio made huge (gradation off).

Cases (issue 6): (a) constant ``R(30°) diag(1/0.02², 1/0.2²) R(30°)ᵀ``;
(b) circular field about the centre, ``1/0.03²`` across and ``1/0.15²`` along
the circles; (c) boundary layer ``diag(100, 1/h(y)²)``, ``h = 0.005 + 0.1|y-0.5|``;
(d) the square minus the disk of radius 0.2 at the centre, field (b).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from anigeo import Metric
from anigeo.meshing import Domain, mesh, mesh_quality

C30, S30 = math.cos(math.radians(30)), math.sin(math.radians(30))


# ------------------------------------------------------------------ metrics in (x, y)
def metric_xy(case: str, x: np.ndarray, y: np.ndarray, scale: float = 1.0):
    """Components ``(Mxx, Mxy, Myy)`` of the case's metric at points ``(x, y)``.

    ``scale`` divides every size of the case (the metric is multiplied by ``scale²``).
    """
    if scale != 1.0:
        return tuple(scale * scale * m for m in metric_xy(case, x, y))
    if case == "a":
        l1, l2 = 1 / 0.02**2, 1 / 0.2**2
        mxx = l1 * C30 * C30 + l2 * S30 * S30
        mxy = (l1 - l2) * C30 * S30
        myy = l1 * S30 * S30 + l2 * C30 * C30
        return np.full_like(x, mxx), np.full_like(x, mxy), np.full_like(x, myy)
    if case in ("b", "d"):
        lr, lt = 1 / 0.03**2, 1 / 0.15**2
        dx, dy = x - 0.5, y - 0.5
        r2 = dx * dx + dy * dy + 1e-12
        return (
            lt + (lr - lt) * dx * dx / r2,
            (lr - lt) * dx * dy / r2,
            lt + (lr - lt) * dy * dy / r2,
        )
    if case == "c":
        hy = 0.005 + 0.1 * np.abs(y - 0.5)
        return np.full_like(x, 100.0), np.zeros_like(x), 1 / hy**2
    raise ValueError(case)


GMSH_EXPR = {
    "a": None,  # filled from the constants below
    "b": (
        "{lt} + ({lr} - {lt}) * (x-0.5)^2 / ((x-0.5)^2 + (y-0.5)^2 + 1e-12)",
        "({lr} - {lt}) * (x-0.5) * (y-0.5) / ((x-0.5)^2 + (y-0.5)^2 + 1e-12)",
        "{lt} + ({lr} - {lt}) * (y-0.5)^2 / ((x-0.5)^2 + (y-0.5)^2 + 1e-12)",
    ),
    "c": ("100", "0", "1 / (0.005 + 0.1 * Fabs(y - 0.5))^2"),
}


def gmsh_expressions(case: str, scale: float = 1.0):
    if scale != 1.0:
        return tuple(f"{scale * scale!r} * ({e})" for e in gmsh_expressions(case))
    if case == "a":
        mxx, mxy, myy = (float(v[0]) for v in metric_xy("a", np.zeros(1), np.zeros(1)))
        return repr(mxx), repr(mxy), repr(myy)
    key = "b" if case == "d" else case
    lr, lt = 1 / 0.03**2, 1 / 0.15**2
    return tuple(e.format(lr=lr, lt=lt) for e in GMSH_EXPR[key])


def sampler_xy(case: str, scale: float = 1.0):
    def f(p):
        mxx, mxy, myy = metric_xy(case, p[:, 0], p[:, 1], scale)
        return np.stack([np.stack([mxx, mxy], -1), np.stack([mxy, myy], -1)], -2)

    return f


def ideal_count(case: str, m: int = 2000, scale: float = 1.0) -> float:
    """``∫ sqrt(det M) dA / (√3/4)`` by the midpoint rule on an m x m grid."""
    t = (np.arange(m) + 0.5) / m
    x, y = np.meshgrid(t, t, indexing="xy")
    mxx, mxy, myy = metric_xy(case, x, y)
    dens = np.sqrt(mxx * myy - mxy * mxy)
    if case == "d":
        dens = np.where((x - 0.5) ** 2 + (y - 0.5) ** 2 > 0.2**2, dens, 0.0)
    return float(scale * scale * dens.sum() / m**2 / (math.sqrt(3) / 4))


# ------------------------------------------------------------------ the two meshers
def run_anigeo(case: str, n: int, rho: float, size, scale: float = 1.0, max_points: int = 50000):
    h = 1.0 / (n - 1)
    ii, jj = np.mgrid[0:n, 0:n] * h
    mxx, mxy, myy = metric_xy(case, jj, ii, scale)  # x = j h, y = i h
    # (i, j) axes = (y, x): swap the components.
    metric = Metric(np.stack([myy, mxy, mxx], axis=-1))
    square = [(0, 0), (0, 1), (1, 1), (1, 0)]
    rings, smooth = [square], ()
    if case == "d":
        k = max(64, int(2 * math.pi * 0.2 / h))  # about one vertex per pixel
        t = np.linspace(0, 2 * math.pi, k, endpoint=False)
        rings.append(np.stack([0.5 + 0.2 * np.sin(t), 0.5 + 0.2 * np.cos(t)], axis=1))
        smooth = (1,)
    t0 = time.perf_counter()
    dom = Domain.from_polygons(rings, (n, n), spacing=h, smooth=smooth)
    # boundary_tol=None: the disk is sampled by metric length only, as gmsh with
    # MeshSizeFromCurvature = 0.
    m = mesh(metric, dom, rho=rho, size=size, max_points=max_points, boundary_tol=None)
    secs = time.perf_counter() - t0
    pts_xy = m.points[:, ::-1]  # (x, y) = (j, i) h
    return pts_xy, m.triangles, secs, m.stats


def run_gmsh(case: str, scale: float = 1.0):
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(f"case_{case}")
        t0 = time.perf_counter()
        occ = gmsh.model.occ
        sq = occ.addRectangle(0, 0, 0, 1, 1)
        if case == "d":
            disk = occ.addDisk(0.5, 0.5, 0, 0.2, 0.2)
            occ.cut([(2, sq)], [(2, disk)])
        occ.synchronize()
        f = gmsh.model.mesh.field.add("MathEvalAniso")
        m11, m12, m22 = gmsh_expressions(case, scale)
        gmsh.model.mesh.field.setString(f, "M11", m11)
        gmsh.model.mesh.field.setString(f, "M12", m12)
        gmsh.model.mesh.field.setString(f, "M22", m22)
        gmsh.model.mesh.field.setString(f, "M13", "0")
        gmsh.model.mesh.field.setString(f, "M23", "0")
        gmsh.model.mesh.field.setString(f, "M33", "1")
        gmsh.model.mesh.field.setAsBackgroundMesh(f)
        gmsh.option.setNumber("Mesh.Algorithm", 7)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.SmoothRatio", 1e9)  # gradation off
        gmsh.model.mesh.generate(2)
        secs = time.perf_counter() - t0
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xy = coords.reshape(-1, 3)[:, :2]
        index = {int(t): k for k, t in enumerate(tags)}
        _, etags, enodes = gmsh.model.mesh.getElements(2)
        tri = np.array([index[int(v)] for v in enodes[0]], dtype=np.int64).reshape(-1, 3)
    finally:
        gmsh.finalize()
    used = np.unique(tri)
    remap = -np.ones(len(xy), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return xy[used], remap[tri], secs


def sharp_corner_min_angle(case: str, P: np.ndarray, T: np.ndarray, limit: float = 20.0):
    """Smallest metric angle over triangles not incident to a square corner sharper than
    ``limit`` degrees in the metric (the issue's exemption), and the sharp corners' angles."""
    sq = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    keep = np.ones(len(T), dtype=bool)
    sharp = []
    for k, c in enumerate(sq):
        u, v = sq[(k + 1) % 4] - c, sq[(k - 1) % 4] - c
        mxx, mxy, myy = (float(a[0]) for a in metric_xy(case, c[:1], c[1:]))
        ip = mxx * u[0] * v[0] + mxy * (u[0] * v[1] + u[1] * v[0]) + myy * u[1] * v[1]
        nu = math.sqrt(mxx * u[0] ** 2 + 2 * mxy * u[0] * u[1] + myy * u[1] ** 2)
        nv = math.sqrt(mxx * v[0] ** 2 + 2 * mxy * v[0] * v[1] + myy * v[1] ** 2)
        ang = math.degrees(math.acos(max(-1.0, min(1.0, ip / (nu * nv)))))
        if ang < limit:
            sharp.append(round(ang, 1))
            d = np.hypot(P[:, 0] - c[0], P[:, 1] - c[1])
            vid = int(np.argmin(d))
            if d[vid] < 1e-9:
                keep &= ~(T == vid).any(axis=1)
    _, ang, _ = _measures(P[:, :2], T[keep], case)
    return float(ang.min(axis=1).min()), sharp


def _measures(P, T, case):
    from anigeo.meshing.quality import _metric_sampler, _tri_measures

    return _tri_measures(
        np.asarray(P, float), np.asarray(T, np.int64), _metric_sampler(sampler_xy(case), 1.0)
    )


# ------------------------------------------------------------------ report
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=401, help="grid size of anigeo's fast marching")
    ap.add_argument("--cases", default="abcd")
    ap.add_argument("--rho", type=float, default=1.2)
    ap.add_argument("--size", default="unit", help="'unit' or a metric edge length")
    args = ap.parse_args(argv)
    size = args.size if args.size == "unit" else float(args.size)
    # Warm numba's caches so that compile/load time is not counted for either mesher.
    warm = Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (41, 41), spacing=1 / 40)
    mesh(Metric.constant(np.eye(2) * 16, (41, 41)), warm, size="unit")
    import scipy.spatial  # noqa: F401  (the mesh repair's first import, ~0.1 s)

    rows = []
    for case in args.cases:
        ideal = ideal_count(case)
        P, T, ta, st = run_anigeo(case, args.n, args.rho, size)
        G, GT, tg = run_gmsh(case)
        # plain dicts: the report adds its own columns to them
        qa = mesh_quality((P, T), sampler_xy(case)).to_dict()
        qg = mesh_quality((G, GT), sampler_xy(case)).to_dict()
        qa["angle_min_x"], sharp = sharp_corner_min_angle(case, P, T)
        qg["angle_min_x"], _ = sharp_corner_min_angle(case, G, GT)
        st = {**st.to_dict(), "sharp_corners": sharp}
        rows.append((case, ideal, qa, qg, ta, tg, st))
    hdr = (
        f"{'case':4} {'mesher':7} {'tris':>6} {'/ideal':>6} {'Qmean':>6} {'Qmin':>5} "
        f"{'ang p5':>6} {'ang min':>7} {'min*':>5} {'ang mean':>8} {'len in':>6} {'len mean':>8} "
        f"{'len std':>7} {'sec':>6}"
    )
    print(f"grid n={args.n}, rho*={args.rho}, size={args.size}")
    print(hdr)
    for case, ideal, qa, qg, ta, tg, st in rows:
        for name, q, t in (("anigeo", qa, ta), ("gmsh", qg, tg)):
            print(
                f"{case:4} {name:7} {q['n_triangles']:6d} {q['n_triangles'] / ideal:6.2f} "
                f"{q['q_mean']:6.3f} {q['q_min']:5.2f} {q['angle_p5']:6.1f} {q['angle_min']:7.1f} "
                f"{q['angle_min_x']:5.1f} "
                f"{q['angle_mean']:8.1f} {q['edge_in_range']:6.2f} {q['edge_mean']:8.3f} "
                f"{q['edge_std']:7.3f} {t:6.2f}"
            )
        print(
            f"{case:4} ideal {ideal:.0f} triangles; time ratio anigeo/gmsh = {ta / tg:.1f}; "
            f"raw complex valid: {st['raw_valid']}, repair: {st['repair']} "
            f"({st['repaired_triangles']} triangles), stop: {st['stop']}, "
            f"input corners sharper than 20° in the metric: {st['sharp_corners'] or 'none'}"
        )
    print(
        "\nmin* = min angle without the triangles at input corners sharper than 20° (issue 6)\n"
        "targets (anigeo): mean Q >= 0.90, angle p5 >= 30, min* >= 20, <= 1.3 ideal, "
        "time <= 3x gmsh"
    )
    n_rep = sum(st["repair"] is not None for *_, st in rows)
    print(f"  repair needed on {n_rep} of {len(rows)} cases")
    for case, ideal, qa, _qg, ta, tg, _ in rows:
        checks = {
            "Q": qa["q_mean"] >= 0.90,
            "p5": qa["angle_p5"] >= 30,
            "min": qa["angle_min_x"] >= 20,
            "count": qa["n_triangles"] <= 1.3 * ideal,
            "time": ta <= 3 * tg,
        }
        print(f"  {case}: " + ", ".join(f"{k} {'ok' if v else 'FAIL'}" for k, v in checks.items()))


if __name__ == "__main__":
    main()
