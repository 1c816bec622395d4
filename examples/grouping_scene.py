"""Perceptual grouping of a synthetic scene: anisotropic vs isotropic vs Euclidean.

Run: ``python examples/grouping_scene.py`` (prints the edge F1 of each metric).
"""

from anigeo import group
from anigeo.grouping.scenes import make_scene, score

scene = make_scene("parallel", seed=6)
for metric in ("anisotropic", "isotropic", "euclidean"):
    g = group(scene.image, scene.points, metric=metric)
    s = score(scene, g.edges)
    print(f"{metric:12s} edge F1 {s['f1']:.2f}, {len(g.curves)} curves")
