"""Batch speed-up (issue 15): `anigeo batch` on 2 worker processes against one process.

Run ``python benchmarks/batch.py [--inputs 20] [--repeats 3] [--sets blobs,camera]``.
Each set is ``--inputs`` files made here from scikit-image data, each run as
a whole command (start-up, Dask cluster and imports included) in turn:

- ``loop``: one ``anigeo COMMAND`` process per input, as a shell loop would;
- ``w0``: ``anigeo batch ... --workers 0``, every input in one process, no Dask;
- ``w1`` / ``w2``: ``anigeo batch ... --workers 1`` / ``2``, a LocalCluster.

Sets: ``blobs`` meshes seeded ``skimage.data.binary_blobs`` masks (256²,
``--metric medial``, about 1 s each); ``scenes`` groups the points of 512²
synthetic scenes (:mod:`anigeo.grouping.scenes`, every category, one points
file per scene through ``{stem}``, about 4 s each); ``camera`` maps
distances on 256² crops of ``skimage.data.camera`` from their centre (0.2 s
each: the cluster's start-up dominates). The numba cache is warm (one
unmeasured run first). The runs of one repeat alternate the modes, so that
a drift of the machine's speed falls on all of them; the table gives the
median seconds and the speed-up of ``w2`` over ``w0`` (and over ``loop``).
Nothing in the batch code was tuned on these inputs: there is no constant to
tune but the report's write interval.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import skimage.io
from skimage import data


def make_inputs(kind: str, n: int, folder: Path) -> tuple[list[Path], list[str]]:
    """``n`` input files of set ``kind`` in ``folder`` and the command's options."""
    files = []
    if kind == "blobs":
        for k in range(n):
            m = data.binary_blobs(256, blob_size_fraction=0.2, volume_fraction=0.35, rng=k)
            p = folder / f"blobs{k:02d}.png"
            skimage.io.imsave(p, (255 * m).astype(np.uint8), check_contrast=False)
            files.append(p)
        return files, ["mesh", "--metric", "medial"]
    if kind == "scenes":
        from anigeo.grouping.scenes import CATEGORIES, make_scene

        for k in range(n):
            sc = make_scene(CATEGORIES[k % len(CATEGORIES)], seed=k, size=512)
            p = folder / f"scenes{k:02d}.png"
            skimage.io.imsave(p, (255 * sc.image).astype(np.uint8), check_contrast=False)
            np.savetxt(folder / f"scenes{k:02d}.csv", sc.points, delimiter=",", header="i,j")
            files.append(p)
        return files, ["group", "--points", str(folder / "{stem}.csv")]
    if kind == "camera":
        img = data.camera()
        rng = np.random.default_rng(0)
        for k in range(n):
            i, j = rng.integers(0, img.shape[0] - 256, 2)
            p = folder / f"camera{k:02d}.png"
            skimage.io.imsave(p, img[i : i + 256, j : j + 256], check_contrast=False)
            files.append(p)
        return files, ["distance", "--seed", "128,128"]
    raise ValueError(f"unknown set {kind!r}")


def anigeo_cmd() -> list[str]:
    return [sys.executable, "-m", "anigeo.cli"]


def run_mode(mode: str, files, opts, out: Path) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    if mode == "loop":
        out.mkdir()
        for f in files:
            target = out / (f.stem + (".vtk" if opts[0] == "mesh" else ""))
            each = [o.replace("{stem}", f.stem) for o in opts[1:]]
            cmd = [*anigeo_cmd(), opts[0], str(f), *each, "--out", str(target)]
            subprocess.run(cmd, check=True, capture_output=True)
    else:
        workers = mode[1:]
        glob = str(files[0].parent / f"{files[0].stem.rstrip('0123456789')}*.png")
        cmd = [*anigeo_cmd(), "batch", opts[0], glob, *opts[1:], "--out", str(out)]
        subprocess.run([*cmd, "--workers", workers], check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sets", default="blobs,scenes,camera")
    ap.add_argument("--modes", default="loop,w0,w1,w2")
    args = ap.parse_args()
    modes = args.modes.split(",")
    print(f"{args.inputs} inputs per set, {args.repeats} repeats, {os.cpu_count()} processors")
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    rows = []
    with tempfile.TemporaryDirectory(prefix="anigeo-batch-bench-") as d:
        d = Path(d)
        for kind in args.sets.split(","):
            src = d / kind
            src.mkdir()
            files, opts = make_inputs(kind, args.inputs, src)
            run_mode("w0", files[:2], opts, d / "warm")  # numba cache warm, files cached
            times = {m: [] for m in modes}
            for _ in range(args.repeats):
                for m in modes:
                    times[m].append(run_mode(m, files, opts, d / f"out-{m}"))
            med = {m: statistics.median(v) for m, v in times.items()}
            rows.append((kind, opts[0], med, times))
    print()
    head = "| set | command | " + " | ".join(f"{m} s" for m in modes) + " | w0 / w2 | loop / w2 |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for kind, cmd, med, _ in rows:
        cells = " | ".join(f"{med[m]:.1f}" for m in modes)
        r0 = med.get("w0", float("nan")) / med.get("w2", float("nan"))
        rl = med.get("loop", float("nan")) / med.get("w2", float("nan"))
        print(f"| {kind} | {cmd} | {cells} | {r0:.2f} | {rl:.2f} |")
    print(f"\nload average after: {os.getloadavg()[0]:.1f}")
    for kind, _, _, times in rows:
        print(kind, {m: [round(t, 1) for t in v] for m, v in times.items()})


if __name__ == "__main__":
    main()
