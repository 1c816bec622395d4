"""Meshing real masks (issue 11): anigeo against gmsh on the same traced contour.

Run ``python benchmarks/meshing_real.py [--masks horse,coins,...] [--metrics
uniform,medial,image] [--size 8]``. Each mask is traced by
:meth:`anigeo.Domain.from_mask` (the half-pixel contour); anigeo meshes it
with ``size="unit"`` under

- ``uniform``: the isotropic metric of edge length ``--size`` px;
- ``medial``: :func:`anigeo.medial_axis_metric` (sizes from the skeleton);
- ``image``: :func:`anigeo.image_size_metric` of the image the mask came from
  (masks with an image only).

The peer is gmsh (PyPI ``gmsh``, the ``bench`` extra) on the *same* traced
contours (one closed spline through each contour's vertices), with a uniform
size of ``--size`` px (Frontal-Delaunay, the default 2-D algorithm), for the
uniform metric only: gmsh takes a metric on a pixel grid only as a background
view, which this script does not build (its anisotropic mode is not compared).
Where gmsh leaves a surface without elements (it cannot recover a boundary
edge where two splines pass within a pixel: the coins' large component, with
Frontal-Delaunay, MeshAdapt and Delaunay alike) its row says so and is kept
out of the angle comparison. gmsh's default puts at least three nodes on a
curve, the first counted twice: a closed spline shorter than about twice the
size gets two distinct nodes, a hole of zero area, and the surface is meshed
over it (every one- to three-pixel hole of the noisy masks). The compared row
(``gmsh``) asks for four (``GMSH_MIN_NODES``), three distinct, so that it
keeps every hole as anigeo does; where some curve is under three sizes long,
gmsh's default is run too (``gmsh-3``: another domain, not compared). Each
row counts the mask's holes the mesh covers whole (``holes filled``; a
target: zero).

``mesh()`` bounds every metric by the mask's width by default
(:func:`anigeo.width_bounded_metric`, ``min_across=4``): where an edge of the
metric is wider than a quarter of the local width (the vessels and text under
the uniform and image metrics, the horse's legs) the metric is scaled up.
That bounded metric is the mesh's own; ``--no-width`` meshes the metric as
given. A mesh of thin strokes at a size wider than them cannot have both an
IoU near 1 and a count near the given metric's ideal: a triangle of shape
quality 0.9 is at most about as wide as the stroke, so its count is at
least ``(size / width)²`` times that ideal; the table gives both ratios.

Measured per mesh, in the mesh's own metric (:func:`anigeo.mesh_quality`):
triangles against the ideal count ``∫ sqrt(det H) dA / (√3/4)`` over the
domain's pixels (and, in brackets, against the given metric's); mean Q,
5th-percentile and minimum metric angle; the minimum angle without triangles at
a contour corner sharper than 20° (the interior angle between the two boundary
edges at a boundary vertex, in the metric: the mask's own corners, which no
mesh can improve); IoU of the rasterised mesh (pixel centres inside a triangle)
against the mask; seconds; whether the raw geodesic Delaunay complex was valid.
The targets of issue 11 are checked at the end.

Masks: the horse silhouette (native and 3x upscaled: bilinear, threshold
0.5), coins (Otsu on a Gaussian-smoothed image; components over 200 px), a
retinal vessel map (Frangi filter of the green channel at 512², threshold;
``vessels256`` is its central 256² quarter, whose medial mesh takes minutes
rather than ten), scanned text (Otsu, inverted), and seeded binary blobs.
Held out for every constant of the fourth round, added when they were fixed:
``blobs2`` (other blobs, finer and at 384²), ``page``
(``skimage.data.page``, a local threshold: text on an uneven background),
``coins2x`` (the coins' mask upscaled 2x: its staircase is two pixels) and
``horse_noisy`` (20% of the horse's boundary pixels flipped). The fifth
round (chords held to the shape, ``boundary.shape_vertices``) was TUNED on
``coins2x`` and ``horse_noisy`` (``SHAPE_BAND``, the fall-off beyond it),
with the first six masks and blobs2 and page as the regression set, and two
masks made after its constants were fixed are held out for it:
``horse2x_noisy`` (the horse upscaled 2x, then 10% of its boundary pixels
flipped) and ``blobs_noisy`` (the blobs with 20% flipped, another seed). On
the upscaled and noisy masks the IoU also measures the staircase and the
noise, which the chords are meant to ignore (raster independence). The
sixth round (a loop of three points keeps a pixel of its curve through the
slides; gmsh keeping every hole) has no constant: the worst triangles were
looked at on ``horse_noisy`` only.

Tuning: the chord bound's constants (``CHORD_ACROSS``, ``CHORD_FLOOR``) and
the medial metric's ``sagitta`` and ``gradation`` were chosen on the horse
(native to 5x, ``benchmarks/medial_resolution.py`` and these rows) and the
ellipse with a slot; ``CHORD_FLOOR`` also on the coins' uniform mesh; the
optimiser's boundary slides (``SLIDE_TOL``) on the horse only. The
vessel map, text and blobs (and the coins under the medial and image
metrics) were not looked at before the constants were fixed: they are held
out. The width bound's ``across`` (4) and aspect cap were chosen on the text and
``vessels256`` under the uniform and image metrics; the horse, coins, blobs,
``horse3x`` and the full vessel map are held out for it. The chord floor's
``CHORD_WIDTH`` was chosen on the text, the medial metric's ``sagitta`` 0.07
and ``FIT_BAND`` 0.35 on the coins' medial mesh; the rest is held out for them.
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np
from scipy import ndimage

import anigeo
from anigeo import Domain, Metric, mesh, mesh_quality
from anigeo.metric.width import WIDTH_ACROSS


# ------------------------------------------------------------------ masks
def _largest(mask: np.ndarray, min_px: int) -> np.ndarray:
    lab, n = ndimage.label(mask)
    if n == 0:
        return mask
    sizes = ndimage.sum(mask, lab, index=np.arange(1, n + 1))
    keep = np.flatnonzero(sizes >= min_px) + 1
    return np.isin(lab, keep)


def _horse_upscaled(k: int) -> np.ndarray:
    """The horse silhouette upscaled ``k`` times (bilinear, threshold 0.5): a k-pixel staircase."""
    import skimage.data as data
    import skimage.transform as tr

    m = (~data.horse()).astype(float)
    return tr.resize(m, (m.shape[0] * k, m.shape[1] * k), order=1, anti_aliasing=False) >= 0.5


def _flip_boundary(m: np.ndarray, share: float, seed: int) -> np.ndarray:
    """``m`` with a random ``share`` of its boundary pixels (either side of the wall) flipped."""
    edge = m ^ ndimage.binary_erosion(m) | (ndimage.binary_dilation(m) ^ m)
    flip = edge & (np.random.default_rng(seed).random(m.shape) < share)
    return m ^ flip


def masks(names):
    """``{name: (mask, image or None)}`` for the requested names."""
    import skimage.data as data
    import skimage.filters as filters
    import skimage.transform as tr

    out = {}
    for name in names:
        if name == "horse":
            out[name] = (~data.horse(), None)
        elif name == "horse3x":
            out[name] = (_horse_upscaled(3), None)
        elif name == "coins":
            img = data.coins().astype(float) / 255
            sm = filters.gaussian(img, 2)
            out[name] = (_largest(sm > filters.threshold_otsu(sm), 200), img)
        elif name == "vessels":
            rgb = data.retina()
            g = tr.resize(rgb[..., 1].astype(float) / 255, (512, 512), anti_aliasing=True)
            v = filters.frangi(g, sigmas=(1, 2, 3), black_ridges=True)
            fov = tr.resize(rgb[..., 0] > 20, (512, 512), order=0) > 0
            v = np.where(ndimage.binary_erosion(fov, iterations=10), v, 0)
            out[name] = (_largest(v > np.percentile(v, 90), 100), g)
        elif name == "vessels256":
            # The central quarter of the vessel map: the whole map's medial mesh
            # takes minutes (issue 12's cost).
            ((m, g),) = masks(["vessels"]).values()
            m, g = m[PAD:-PAD, PAD:-PAD][128:384, 128:384], g[PAD:-PAD, PAD:-PAD][128:384, 128:384]
            out[name] = (_largest(m, 30), g)
        elif name == "text":
            img = data.text().astype(float) / 255
            out[name] = (_largest(img < filters.threshold_otsu(img), 20), img)
        elif name == "blobs":
            m = data.binary_blobs(256, blob_size_fraction=0.15, volume_fraction=0.4, rng=3)
            out[name] = (_largest(m, 50), None)
        elif name == "blobs2":
            m = data.binary_blobs(384, blob_size_fraction=0.08, volume_fraction=0.35, rng=7)
            out[name] = (_largest(m, 50), None)
        elif name == "page":
            # A scanned page with an uneven background: a local threshold.
            img = data.page().astype(float) / 255
            ink = img < filters.threshold_local(img, 35, offset=0.05)
            out[name] = (_largest(ink, 20), img)
        elif name == "coins2x":
            ((m, img),) = masks(["coins"]).values()
            m, img = m[PAD:-PAD, PAD:-PAD], img[PAD:-PAD, PAD:-PAD]
            up = tr.resize(m.astype(float), (2 * m.shape[0], 2 * m.shape[1]), order=1)
            out[name] = (up >= 0.5, tr.resize(img, up.shape, order=1))
        elif name == "horse_noisy":
            # The horse with 20% of its boundary pixels (inside and outside) flipped.
            out[name] = (_largest(_flip_boundary(~data.horse(), 0.2, 5), 50), None)
        elif name == "horse2x_noisy":
            # Held out for the shape of the contours: the horse upscaled twice
            # (a two-pixel staircase), then 10% of its boundary pixels flipped.
            out[name] = (_largest(_flip_boundary(_horse_upscaled(2), 0.1, 13), 50), None)
        elif name == "blobs_noisy":
            # Held out for the shape of the contours: the blobs with 20% of
            # their boundary pixels flipped, at another seed.
            ((m, _),) = masks(["blobs"]).values()
            m = m[PAD:-PAD, PAD:-PAD]
            out[name] = (_largest(_flip_boundary(m, 0.2, 11), 50), None)
        else:
            raise SystemExit(f"unknown mask {name!r}")
    # A margin of background, so that no contour (nor gmsh's spline through
    # it) reaches the grid's edge.
    return {
        k: (np.pad(m, PAD), None if im is None else np.pad(im, PAD, mode="edge"))
        for k, (m, im) in out.items()
    }


PAD = 4


def source_mask(name: str):
    """The mask an upscaled or noisy mask was made from, at its grid (padded), or None.

    For the IoU against the shape rather than its staircase or noise (printed
    as ``src``, not a target): ``horse_noisy`` and ``blobs_noisy`` their mask
    before the flips, ``horse2x_noisy`` the 2x horse before them, ``coins2x``
    the coins' smoothed image upscaled 2x (bilinear) and then thresholded
    (Otsu of the image, components over 800 px): the shape the 2x staircase
    digitises twice as coarsely.
    """
    import skimage.data as data
    import skimage.filters as filters
    import skimage.transform as tr

    if name in ("horse_noisy", "blobs_noisy"):
        ((m, _),) = masks([name.split("_")[0]]).values()
        return m
    if name == "horse2x_noisy":
        return np.pad(_largest(_horse_upscaled(2), 50), PAD)
    if name == "coins2x":
        sm = filters.gaussian(data.coins().astype(float) / 255, 2)
        up = tr.resize(sm, (2 * sm.shape[0], 2 * sm.shape[1]), order=1)
        return np.pad(_largest(up > filters.threshold_otsu(sm), 800), PAD)
    return None


# ------------------------------------------------------------------ metrics
def make_metric(kind: str, mask: np.ndarray, image, size: float):
    if kind == "uniform":
        return Metric.constant(np.eye(2) / size**2, mask.shape)
    if kind == "medial":
        return anigeo.medial_axis_metric(mask)
    if kind == "image":
        if image is None:
            return None
        return anigeo.image_size_metric(image, h_min=2.0, h_max=4 * size)
    raise SystemExit(f"unknown metric {kind!r}")


def ideal_count(metric: Metric, mask: np.ndarray) -> float:
    det = metric.h00 * metric.h11 - metric.h01**2
    return float(np.sqrt(np.maximum(det, 0))[mask].sum() / (math.sqrt(3) / 4))


# ------------------------------------------------------------------ measures
def coverage(P: np.ndarray, T: np.ndarray, shape) -> np.ndarray:
    """The pixels (bool, ``shape``) whose centre lies inside some triangle."""
    from skimage.draw import polygon

    cov = np.zeros(shape, dtype=bool)
    for t in T:
        rr, cc = polygon(P[t, 0], P[t, 1], shape=shape)
        cov[rr, cc] = True
    return cov


def iou(P: np.ndarray, T: np.ndarray, mask: np.ndarray, cov=None) -> float:
    """IoU of the pixel centres inside some triangle against the mask."""
    if cov is None:
        cov = coverage(P, T, mask.shape)
    inter = (cov & mask).sum()
    return float(inter / max((cov | mask).sum(), 1))


def holes_filled(cov: np.ndarray, mask: np.ndarray) -> int:
    """How many of the mask's holes have every pixel centre inside the mesh: meshed over.

    A hole is a component of the background (8-connected, as the traced
    contours have it) that does not reach the grid's edge.
    """
    lab, n = ndimage.label(~mask, structure=np.ones((3, 3)))
    edge = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    size = np.bincount(lab.ravel(), minlength=n + 1)
    inside = np.bincount(lab.ravel(), weights=cov.ravel(), minlength=n + 1)
    hole = np.ones(n + 1, dtype=bool)
    hole[edge] = False
    hole[0] = False
    return int((hole & (inside == size)).sum())


def min_angle_off_corners(P, T, metric: Metric, limit: float = 20.0):
    """Smallest metric angle without triangles at boundary vertices sharper than ``limit``.

    Angles are :func:`anigeo.mesh_quality`'s (each triangle in the metric at
    its centroid). A boundary vertex's interior angle is the sum of its
    triangles' angles there; below ``limit`` the mask itself has a corner that
    sharp, which bounds every mesh of it.
    """
    from anigeo.meshing.quality import _metric_sampler, _tri_measures

    _, ang, _ = _tri_measures(P, T, _metric_sampler(metric, 1.0))
    ang_at = np.zeros(len(P))
    for k in range(3):
        np.add.at(ang_at, T[:, k], ang[:, k])
    edges = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    uniq, cnt = np.unique(edges, axis=0, return_counts=True)
    on_b = np.zeros(len(P), dtype=bool)
    on_b[uniq[cnt == 1].ravel()] = True
    sharp = on_b & (ang_at < limit)
    keep = ~sharp[T].any(axis=1)
    return float(ang[keep].min()) if keep.any() else float("nan"), int(sharp.sum())


# ------------------------------------------------------------------ gmsh
#: Nodes gmsh puts at least on each closed spline, the first counted twice.
#: Its default, 3, leaves a curve shorter than about twice the size with two
#: distinct nodes: a hole of zero area, meshed over (every one- to three-pixel
#: hole of the noisy masks). Four give it three, a triangle: the holes are
#: kept, as anigeo keeps them.
GMSH_MIN_NODES = 4


def run_gmsh(dom: Domain, size: float, min_nodes: int = GMSH_MIN_NODES):
    """gmsh on the traced polylines of ``dom`` with a uniform size (pixels).

    ``min_nodes`` is gmsh's ``Mesh.MinimumCurveNodes`` (:data:`GMSH_MIN_NODES`;
    gmsh's own default, 3, meshes over holes shorter than about twice ``size``).
    Returns ``(points, triangles, seconds, empty)``. gmsh's default 2-D
    algorithm (Frontal-Delaunay) can fail to recover a boundary edge where two
    splines pass within a pixel (the coins that touch) and then leaves that
    surface without elements, with only a warning; such surfaces are meshed
    again with MeshAdapt (algorithm 1), then Delaunay (5), and ``empty`` counts the surfaces
    that still have no triangle (the row is then marked and kept out of the
    angle comparison).
    """
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("mask")
        t0 = time.perf_counter()
        geo = gmsh.model.geo
        loops_by_comp: dict[int, list[int]] = {}
        # The outer curve of each component first: gmsh's first loop bounds the surface.
        for curve in sorted(dom.curves, key=lambda c: c.is_hole):
            comp = curve.component
            pts = np.asarray(curve.points, float)
            # One closed spline through the contour's vertices, so that gmsh is
            # free to place boundary nodes at the size (a polyline of 1 px
            # segments would force one node per vertex).
            tags = [geo.addPoint(float(q[1]), float(-q[0]), 0.0, size) for q in pts]
            spline = geo.addSpline(tags + tags[:1])
            loops_by_comp.setdefault(int(comp), []).append(geo.addCurveLoop([spline]))
        surfaces = [geo.addPlaneSurface(loops) for loops in loops_by_comp.values()]
        geo.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.MinimumCurveNodes", min_nodes)
        gmsh.model.mesh.generate(2)

        def empty_surfaces():
            return [s for s in surfaces if not len(gmsh.model.mesh.getElements(2, s)[1])]

        for algorithm in (1, 5):  # MeshAdapt, then Delaunay
            failed = empty_surfaces()
            if not failed:
                break
            for s in failed:
                gmsh.model.mesh.setAlgorithm(2, s, algorithm)
            gmsh.model.mesh.clear()
            gmsh.model.mesh.generate(2)
        empty = len(empty_surfaces())
        secs = time.perf_counter() - t0
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = coords.reshape(-1, 3)
        index = {int(t): k for k, t in enumerate(tags)}
        tris = []
        for _, _, enodes in zip(*gmsh.model.mesh.getElements(2), strict=True):
            tris.append(np.array([index[int(v)] for v in enodes], dtype=np.int64).reshape(-1, 3))
    finally:
        gmsh.finalize()
    T = np.concatenate(tris)
    P = np.stack([-xyz[:, 1], xyz[:, 0]], axis=1)  # back to (i, j)
    used = np.unique(T)
    remap = -np.ones(len(P), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return P[used], remap[T], secs, empty


# ------------------------------------------------------------------ report
def measure(P, T, metric, mask, ideal):
    q = mesh_quality((P, T), metric)
    amin_x, n_sharp = min_angle_off_corners(P, T, metric)
    cov = coverage(P, T, mask.shape)
    return {
        "filled": holes_filled(cov, mask),
        "tris": int(len(T)),
        "ratio": len(T) / ideal,
        "q": q.q_mean,
        "p5": q.angle_p5,
        "min": q.angle_min,
        "min_x": amin_x,
        "sharp": n_sharp,
        "iou": iou(P, T, mask, cov),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--masks",
        default="horse,horse3x,coins,vessels,text,blobs,blobs2,page,coins2x,horse_noisy,"
        "horse2x_noisy,blobs_noisy",
    )
    ap.add_argument("--metrics", default="uniform,medial,image")
    ap.add_argument("--size", type=float, default=8.0, help="uniform edge length, px")
    ap.add_argument("--max-points", type=int, default=100000)
    ap.add_argument("--no-gmsh", action="store_true")
    ap.add_argument(
        "--no-fit", action="store_true", help="mesh(fit_pixels=False): points on the contour"
    )
    ap.add_argument(
        "--no-width",
        action="store_true",
        help="mesh(min_across=None): the metric as given, not bounded by the mask's width",
    )
    args = ap.parse_args(argv)
    warm = np.zeros((30, 30), bool)
    warm[5:25, 5:25] = True
    mesh(Metric.constant(np.eye(2) / 16, warm.shape), Domain.from_mask(warm), size="unit")

    rows = []
    for name, (mask, image) in masks(args.masks.split(",")).items():
        dom = Domain.from_mask(mask)
        for kind in args.metrics.split(","):
            metric = make_metric(kind, mask, image, args.size)
            if metric is None:
                continue
            # What mesh() meshes: the metric scaled up where its edges are wider
            # than the mask (anigeo.width_bounded_metric, on by default).
            given = metric
            user_ideal = ideal_count(metric, mask)
            if not args.no_width:
                metric = anigeo.width_bounded_metric(metric, mask)
            ideal = ideal_count(metric, mask)
            t0 = time.perf_counter()
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                m = mesh(
                    given,
                    dom,
                    size="unit",
                    max_points=args.max_points,
                    fit_pixels=not args.no_fit,
                    min_across=None if args.no_width else WIDTH_ACROSS,
                )
            secs = time.perf_counter() - t0
            r = measure(m.points, m.triangles, metric, mask, ideal)
            src = source_mask(name)
            if src is not None:
                r["iou_src"] = iou(m.points, m.triangles, src)
            r.update(
                user=len(m.triangles) / user_ideal,
                mask=name,
                metric=kind,
                mesher="anigeo",
                sec=secs,
                raw=m.stats.raw_valid,
                why=_raw_check(m.stats.raw_error),
                stop=m.stats.stop,
                warn=len(caught),
            )
            rows.append(r)
            print(_line(r), flush=True)
            if kind != "uniform" or args.no_gmsh:
                continue
            # gmsh keeping every curve (the comparison), and where a curve is
            # short enough for its default to make it two nodes, that default
            # too (it meshes over such holes: another domain, not compared).
            variants = [("gmsh", GMSH_MIN_NODES)]
            if min(c.length for c in dom.curves) < 3 * args.size:
                variants.append(("gmsh-3", 3))
            for label, min_nodes in variants:
                try:
                    G, GT, tg, empty = run_gmsh(dom, args.size, min_nodes)
                except ImportError:
                    break
                g = measure(G, GT, metric, mask, user_ideal)
                g.update(
                    user=len(GT) / user_ideal,
                    mask=name,
                    metric=kind,
                    mesher=label,
                    sec=tg,
                    raw=None,
                    why="",
                    stop=f"{empty} empty surface(s)" if empty else "-",
                    warn=0,
                    empty=empty,
                )
                rows.append(g)
                print(_line(g), flush=True)

    print("\ntargets (anigeo): mean Q >= 0.90, p5 >= 30, min* >= 20 (or >= gmsh's), IoU >= 0.99,")
    print("  count <= 1.3 ideal, no hole of the mask meshed over; min* = min angle off mask")
    print("  corners sharper than 20 degrees; gmsh keeping every hole (gmsh-3 is not compared)")
    by_key = {(r["mask"], r["metric"], r["mesher"]): r for r in rows}
    for r in rows:
        if r["mesher"] != "anigeo":
            continue
        g = by_key.get((r["mask"], r["metric"], "gmsh"))
        if g is not None and g["empty"]:
            g = None  # gmsh left part of the domain unmeshed: no fair comparison
        checks = {
            "Q": r["q"] >= 0.90,
            "p5": r["p5"] >= 30,
            "min*": r["min_x"] >= 20 or (g is not None and r["min_x"] >= g["min_x"]),
            "IoU": r["iou"] >= 0.99,
            "count": r["ratio"] <= 1.3,
            "holes": r["filled"] == 0,
        }
        if g is not None:
            checks["min vs gmsh"] = r["min_x"] >= g["min_x"]
            checks[f"time x{r['sec'] / g['sec']:.1f}"] = True
        print(
            f"  {r['mask']:8s} {r['metric']:8s} "
            + ", ".join(f"{k} {'ok' if v else 'FAIL'}" for k, v in checks.items())
        )
    n = sum(r["mesher"] == "anigeo" for r in rows)
    bad = sum(r["mesher"] == "anigeo" and not r["raw"] for r in rows)
    print(f"  raw geodesic Delaunay complex invalid (repaired) on {bad} of {n} meshes")
    whys = [r["why"] for r in rows if r["mesher"] == "anigeo" and not r["raw"]]
    for w in sorted(set(whys)):
        print(f"    first failed check {w}: {whys.count(w)}")


def _raw_check(error) -> str:
    """The kind of check the raw complex failed first (``MeshStats.raw_error``), in a word."""
    if not error:
        return ""
    for key, word in (
        ("two triangles", "overlap"),
        ("bounds one triangle", "gap"),
        ("is not an edge of the mesh", "missing-boundary-edge"),
        ("not a vertex of any triangle", "isolated-point"),
        ("counter-clockwise", "inverted"),
        ("mesh area", "area"),
        ("Euler", "topology"),
    ):
        if key in error:
            return word
    return "other"


def _line(r):
    return (
        f"{r['mask']:8s} {r['metric']:8s} {r['mesher']:6s} tris {r['tris']:6d} "
        f"/ideal {r['ratio']:5.2f} (given {r['user']:5.2f})  Q {r['q']:.3f}  p5 {r['p5']:5.1f}  "
        f"min {r['min']:5.1f}  "
        f"min* {r['min_x']:5.1f} ({r['sharp']} sharp)  IoU {r['iou']:.4f}"
        + (f" ({r['filled']} holes filled)" if r["filled"] else "")
        + (f" (src {r['iou_src']:.4f})" if "iou_src" in r else "")
        + f"  {r['sec']:6.2f} s  "
        f"raw valid {r['raw']} {r['why']}  stop {r['stop']}"
    )


if __name__ == "__main__":
    main()
