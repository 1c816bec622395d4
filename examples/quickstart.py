"""Distance map, Voronoi diagram, geodesics and a farthest-point sampling on a rotating field.

Run: ``python examples/quickstart.py [OUTDIR]`` (writes quickstart.png).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import anigeo
from anigeo.plot import distance, save_figure

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
n = 256
theta = np.broadcast_to(np.pi * np.arange(n) / (n - 1), (n, n))
metric = anigeo.Metric.from_eigen(theta, 25.0, 1.0)  # kappa = 5

prop = anigeo.fast_marching(metric, [[128, 128]])
paths = [anigeo.geodesic(prop, p) for p in [(5, 5), (5, 250), (250, 5), (250, 250), (10, 128)]]

sample = anigeo.farthest_point_sampling(metric, 40)
vd = anigeo.voronoi_diagram(sample)
print(f"{sample.n_seeds} seeds, {len(vd.edges)} Delaunay edges, {len(vd.triangles)} triangles")

fig, ax = plt.subplots(1, 2, figsize=(10, 5))
distance(prop, ax[0], levels=15, title="distance from the centre and geodesics")
for g in paths:
    ax[0].plot(g[:, 1], g[:, 0], "r-", lw=1)
distance(sample, ax[1], title="farthest point sampling, 40 seeds")
for i, j in vd.edges:
    e = vd.edge_path(i, j)
    ax[1].plot(e[:, 1], e[:, 0], "k-", lw=0.6)
print("wrote", save_figure(fig, out / "quickstart.png"))
