"""anigeo.plot draws without choosing a matplotlib backend (issue 14).

Each check runs in a fresh interpreter: a backend, once resolved, stays for
the life of the process, so the test suite's own (Agg under CI) would hide a
module that switches it at import.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")

# Every public drawing function of anigeo.plot, on small inputs, then a PNG.
DRAW_ALL = textwrap.dedent(
    """
    import sys, tempfile, pathlib
    import matplotlib
    # get_backend() itself resolves an unset backend (importing pyplot): only
    # ask when one was set.
    ask = "--backend" in sys.argv
    before = matplotlib.get_backend() if ask else "-"
    import numpy as np
    import anigeo
    import anigeo.plot as P
    from anigeo.plot.grouping import grouping_svg

    metric = anigeo.Metric.from_eigen(0.3, 4.0, 1.0, shape=(24, 24))
    prop = anigeo.fast_marching(metric, [[5, 5], [18, 18], [5, 18]])
    vd = anigeo.voronoi_diagram(prop)
    image = np.zeros((24, 24))
    image[12, 3:21] = 1.0
    g = anigeo.group(image, [[12, 4], [12, 10], [12, 16]], metric="euclidean")
    domain = anigeo.Domain.from_mask(np.ones((20, 20), bool))
    m = anigeo.mesh(domain=domain, metric=anigeo.Metric.constant(np.eye(2), (20, 20)),
                    size=6.0)
    axes = [
        P.distance(prop, levels=3),
        P.delaunay_graph(vd),
        P.tensors(metric),
        P.grouping_overlay(g, image=image),
        P.grouping_figure(g, image)[0].axes[0],
        P.mesh(m),
    ]
    assert P.boundaries(prop.labels).any()
    assert grouping_svg(g, image.shape).startswith("<?xml")
    fig, ax = P.subplots()
    with tempfile.TemporaryDirectory() as d:
        for k, a in enumerate(axes + [ax]):
            P.save_figure(a.figure, pathlib.Path(d) / f"{k}.png")
    pyplot = "matplotlib.pyplot" in sys.modules
    print(before, matplotlib.get_backend() if ask else "-", pyplot)
    """
)


def _run(code: str, *args: str, **env_changes) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "DISPLAY")}
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    env.update(env_changes)
    out = subprocess.run(
        [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


def test_drawing_keeps_the_users_backend():
    before, after, pyplot = _run(DRAW_ALL, "--backend", MPLBACKEND="svg")
    assert before == "svg"
    assert after == "svg"
    # Not even imported: pyplot is where a backend gets resolved.
    assert pyplot == "False"


def test_drawing_keeps_a_backend_chosen_by_use():
    code = "import matplotlib; matplotlib.use('pdf')\n" + DRAW_ALL
    before, after, _ = _run(code, "--backend")
    assert (before, after) == ("pdf", "pdf")


def test_figures_save_headless_without_mplbackend():
    # No MPLBACKEND and no DISPLAY, as in a plain terminal over ssh: saving a
    # Figure goes through the Agg canvas without any backend switch.
    _, _, pyplot = _run(DRAW_ALL)
    assert pyplot == "False"
