"""Anisotropic mesh of scikit-image's horse silhouette, stretched along its medial axis.

Run: ``python examples/mesh_horse.py [OUTDIR]`` (writes horse.vtu and horse_mesh.png).
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import skimage.data

import anigeo
from anigeo.plot import mesh as plot_mesh
from anigeo.plot import save_figure

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
mask = ~skimage.data.horse()  # True inside the horse
metric = anigeo.medial_axis_metric(mask)
m = anigeo.mesh(metric, mask, size="unit")  # a mask is a Domain.from_mask
q = anigeo.mesh_quality(m, metric)
print(f"{m.n_points} points, {m.n_triangles} triangles, mean Q {q.q_mean:.3f}")
m.write(out / "horse.vtu")  # open in ParaView: same way up as the image
fig, ax = plt.subplots(figsize=(7, 6))
plot_mesh(m, ax, title="horse, medial-axis metric")
print("wrote", out / "horse.vtu", "and", save_figure(fig, out / "horse_mesh.png"))
