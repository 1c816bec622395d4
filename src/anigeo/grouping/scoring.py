"""Scores of a grouping against a scene's ground truth (:mod:`anigeo.grouping.scenes`).

Edge precision / recall / F1 against the true consecutive pairs, the exact
scene and exact-curve counts, and the Hausdorff distance between true and
recovered curves. See docs/design.md, "Grouping".
"""

from __future__ import annotations

import numpy as np

__all__ = ["score", "hausdorff"]


def hausdorff(a, b) -> float:
    """Symmetric Hausdorff distance between two point sets / polylines (pixels).

    Parameters
    ----------
    a, b : ndarray, shape (La, 2) and (Lb, 2)
        Sampled curves; sample them densely (≤ 1 px) for a curve distance.
    """
    from scipy.spatial.distance import directed_hausdorff

    a = np.asarray(a, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1, 2)
    if a.shape[0] == 0 or b.shape[0] == 0:
        return float("inf")
    return float(max(directed_hausdorff(a, b)[0], directed_hausdorff(b, a)[0]))


def _densify(poly, step=0.5):
    poly = np.asarray(poly, float).reshape(-1, 2)
    if poly.shape[0] < 2:
        return poly
    out = [poly[:1]]
    for p, q in zip(poly[:-1], poly[1:], strict=True):
        k = max(int(np.ceil(np.linalg.norm(q - p) / step)), 1)
        t = np.arange(1, k + 1)[:, None] / k
        out.append(p + t * (q - p))
    return np.concatenate(out)


def _exact_curves(scene, pred: set[tuple[int, int]]) -> int:
    """How many true curves the edges ``pred`` recover exactly."""
    owner = np.full(scene.n_points, -1)
    for k, idx in enumerate(scene.curves):
        owner[np.asarray(idx, dtype=int)] = k
    touching: list[set] = [set() for _ in scene.curves]
    for a, b in pred:
        touching[owner[a]].add((a, b))
        if owner[b] != owner[a]:
            touching[owner[b]].add((a, b))
    count = 0
    for k, (idx, cl) in enumerate(zip(scene.curves, scene.closed, strict=True)):
        seq = list(idx) + ([idx[0]] if cl and len(idx) > 2 else [])
        true = {
            (min(int(a), int(b)), max(int(a), int(b)))
            for a, b in zip(seq[:-1], seq[1:], strict=True)
        }
        count += touching[k] == true
    return count


def score(scene, edges, curves=None) -> dict:
    """Compare a grouping with the scene's ground truth.

    Parameters
    ----------
    scene : Scene
    edges : iterable of (i, j)
        The kept edges of the grouping.
    curves : list of (indices, polyline), optional
        The recovered curves (point indices, geometric realization (L, 2)),
        for the Hausdorff distance; e.g. ``[(c.indices, c.polyline) for c in
        grouping.curves]``.

    Returns
    -------
    dict
        ``tp``, ``n_pred``, ``n_true`` (edge counts), ``precision``,
        ``recall``, ``f1``, ``exact`` (the kept edges are exactly the true
        consecutive pairs), ``curves_exact`` and ``n_curves`` (how many of the
        true curves are recovered exactly: the kept edges touching their
        points are exactly their consecutive pairs, closing pair included),
        and with ``curves`` also ``hausdorff``: for each
        true curve, the symmetric Hausdorff distance (pixels) to the
        recovered curve holding most of its points, averaged over the true
        curves. A true curve none of whose points is on a recovered curve is
        compared with its bare points.
    """
    pred = {(min(int(a), int(b)), max(int(a), int(b))) for a, b in edges}
    true = scene.true_edges()
    tp = len(pred & true)
    prec = tp / len(pred) if pred else 1.0
    rec = tp / len(true) if true else 1.0
    f1 = 2 * prec * rec / (prec + rec) if prec + rec > 0 else 0.0
    out = {
        "tp": tp,
        "n_pred": len(pred),
        "n_true": len(true),
        "precision": prec,
        "recall": rec,
        "f1": f1,
        "exact": pred == true,
        "curves_exact": _exact_curves(scene, pred),
        "n_curves": len(scene.curves),
    }
    if curves is not None:
        owner = np.full(scene.n_points, -1)
        for k, (idx, _poly) in enumerate(curves):
            owner[np.asarray(idx, dtype=int)] = k
        hs = []
        for idx, line in zip(scene.curves, scene.polylines, strict=True):
            own = owner[idx]
            own = own[own >= 0]
            if own.size:
                k = int(np.bincount(own).argmax())
                rec_line = _densify(curves[k][1])
            else:
                rec_line = scene.points[idx]
            hs.append(hausdorff(rec_line, line))
        out["hausdorff"] = float(np.mean(hs))
    return out
