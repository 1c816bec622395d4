"""Bad-input table (issue 10): every public function of ``anigeo`` and ``anigeo.plot``.

Each row calls one function with one hostile input and expects a ``TypeError``
or ``ValueError`` whose message names the offending argument. Inputs that are
legitimately accepted (a disconnected domain, a one-pixel domain, ...) are in
:func:`test_accepted_inputs`, which checks the documented behaviour instead.
``test_table_covers_every_public_function`` keeps the table complete when the
API grows.
"""

from __future__ import annotations

import functools

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import anigeo  # noqa: E402
import anigeo.plot  # noqa: E402
from anigeo import Domain, Metric, TensorField  # noqa: E402
from anigeo import voronoi_diagram as vd  # noqa: E402

N = 16
NAN = float("nan")
INF = float("inf")
EYE = np.eye(2)
SQ = [(1, 1), (1, 12), (12, 12), (12, 1)]


# --------------------------------------------------------------------------- fixtures
# Built once, lazily: the table is collected before any test runs.
@functools.cache
def metric():
    return Metric.constant(EYE, (N, N))


@functools.cache
def prop():
    return anigeo.fast_marching(metric(), [(4.0, 4.0), (11.0, 11.0)])


@functools.cache
def image():
    ii, jj = np.mgrid[0:N, 0:N]
    return np.exp(-(((jj - 8.0) / 1.5) ** 2)) + 0.01 * np.sin(ii)


@functools.cache
def domain():
    return Domain.from_polygons([SQ], (N, N))


@functools.cache
def a_mesh():
    return anigeo.mesh(metric(), domain(), size=4.0)


@functools.cache
def a_grouping():
    return anigeo.group(image(), [(2.0, 8.0), (8.0, 8.0), (13.0, 8.0)], metric="euclidean")


def fresh_prop():
    return anigeo.fast_marching(metric(), [(4.0, 4.0), (11.0, 11.0)])


def tensors(h00, h01, h11):
    return np.stack([np.full((N, N), v) for v in (h00, h01, h11)], axis=-1)


def asym():
    t = np.tile(np.eye(2), (N, N, 1, 1))
    t[3, 4, 0, 1] = 0.5
    return t


# --------------------------------------------------------------------------- the table
E, T = ValueError, TypeError
R = []  # (function name, case, callable, exception, message pattern)


def row(func, case, call, exc, match):
    R.append(pytest.param(func, call, exc, match, id=f"{func}-{case}"))


# Metric and TensorField (constructors and builders)
row("Metric", "nan", lambda: Metric(tensors(1, NAN, 1)), E, r"metric.*non-finite.*pixel")
row("Metric", "inf", lambda: Metric(tensors(INF, 0, 1)), E, r"metric.*non-finite")
row("Metric", "indefinite", lambda: Metric(tensors(1, 2, 1)), E, r"metric.*positive definite")
row("Metric", "asymmetric", lambda: Metric(asym()), E, r"metric.*symmetric")
row("Metric", "shape", lambda: Metric(np.ones((N, N, 4))), E, r"metric.*shape")
row("Metric", "dtype", lambda: Metric(np.full((N, N, 3), "a")), T, r"metric")
row("Metric.constant", "nan", lambda: Metric.constant([[1, NAN], [NAN, 1]], (4, 4)), E, "H")
row("Metric.constant", "indef", lambda: Metric.constant([[1, 0], [0, -1]], (4, 4)), E, "H.*def")
row("Metric.constant", "asym", lambda: Metric.constant([[1, 0.5], [0, 1]], (4, 4)), E, "H.*sym")
row("Metric.constant", "3x3", lambda: Metric.constant(np.eye(3), (4, 4)), E, r"H must be a 2x2")
row("Metric.constant", "shape", lambda: Metric.constant(EYE, (0, 4)), E, r"shape")
row("Metric.constant", "shape type", lambda: Metric.constant(EYE, "big"), T, r"shape")
row("Metric.isotropic", "zero", lambda: Metric.isotropic(np.zeros((4, 4))), E, r"W must be")
row("Metric.isotropic", "nan", lambda: Metric.isotropic(np.full((4, 4), NAN)), E, r"W must be")
row("Metric.isotropic", "scalar", lambda: Metric.isotropic(1.0), E, r"shape is required")
row("Metric.isotropic", "3-D", lambda: Metric.isotropic(np.ones((2, 2, 2))), E, r"W must be a 2-D")
row("Metric.from_eigen", "neg", lambda: Metric.from_eigen(0.0, -1.0, 1.0, (4, 4)), E, r"lam")
row("Metric.from_eigen", "nan", lambda: Metric.from_eigen(NAN, 1.0, 1.0, (4, 4)), E, r"theta")
row("Metric.from_function", "noncall", lambda: Metric.from_function(3, (4, 4)), T, r"f")
row("Metric.with_anisotropy", "1", lambda: metric().with_anisotropy(1.0), E, r"alpha")
row("TensorField", "nan", lambda: TensorField(tensors(NAN, 0, 1)), E, r"data.*non-finite")
row("TensorField", "not psd", lambda: TensorField(tensors(-1, 0, 1)), E, r"data.*semi-definite")
row("TensorField", "shape", lambda: TensorField(np.ones((N, 3))), E, r"data")

# fast_marching
fm = anigeo.fast_marching
row("fast_marching", "metric None", lambda: fm(None, [(1, 1)]), T, r"metric must be")
row("fast_marching", "metric array", lambda: fm(np.ones((N, N)), [(1, 1)]), T, r"metric")
row("fast_marching", "seed off grid", lambda: fm(metric(), [(1, 40)]), E, r"seeds\[0\].*grid")
row("fast_marching", "seed nan", lambda: fm(metric(), [(1, NAN)]), E, r"seeds\[0\].*finite")
row("fast_marching", "seeds empty", lambda: fm(metric(), np.empty((0, 2))), E, r"seeds is empty")
row("fast_marching", "seeds shape", lambda: fm(metric(), [(1, 2, 3)]), E, r"seeds.*shape")
row("fast_marching", "seeds str", lambda: fm(metric(), "a"), T, r"seeds")
row(
    "fast_marching",
    "seed masked",
    lambda: fm(metric(), [(1, 1)], domain=np.arange(N * N).reshape(N, N) > 40),
    E,
    r"seeds\[0\].*domain",
)
row(
    "fast_marching",
    "domain empty",
    lambda: fm(metric(), [(1, 1)], domain=np.zeros((N, N), bool)),
    E,
    r"domain is empty",
)
row(
    "fast_marching",
    "domain shape",
    lambda: fm(metric(), [(1, 1)], domain=np.ones((3, 3), bool)),
    E,
    r"domain has shape",
)
row(
    "fast_marching",
    "domain dtype",
    lambda: fm(metric(), [(1, 1)], domain=np.full((N, N), 0.5)),
    T,
    r"domain must be a boolean",
)
row("fast_marching", "spacing 0", lambda: fm(metric(), [(1, 1)], spacing=0), E, r"spacing")
row("fast_marching", "spacing nan", lambda: fm(metric(), [(1, 1)], spacing=NAN), E, r"spacing")
row("fast_marching", "spacing tiny", lambda: fm(metric(), [(1, 1)], spacing=1e-200), E, "spacing")
row("fast_marching", "spacing huge", lambda: fm(metric(), [(1, 1)], spacing=1e200), E, "spacing")
row("fast_marching", "spacing str", lambda: fm(metric(), [(1, 1)], spacing="1"), T, r"spacing")
row("fast_marching", "stop nan", lambda: fm(metric(), [(1, 1)], stop_value=NAN), E, r"stop_value")
row("fast_marching", "stop -1", lambda: fm(metric(), [(1, 1)], stop_value=-1), E, r"stop_value")
row("fast_marching", "stop str", lambda: fm(metric(), [(1, 1)], stop_value="x"), T, r"stop_value")
row("fast_marching", "factoring -1", lambda: fm(metric(), [(1, 1)], factoring=-1), E, "factoring")
row(
    "fast_marching",
    "factoring 2 seeds",
    lambda: fm(metric(), [(1, 1), (5, 5)], factoring=3),
    E,
    r"factoring",
)

# Propagation methods
row("Propagation.add_seed", "off grid", lambda: fresh_prop().add_seed((99, 1)), E, r"point\[0\]")
row("Propagation.add_seed", "nan", lambda: fresh_prop().add_seed((NAN, 1)), E, r"point\[0\]")
row(
    "Propagation.add_seed",
    "two points",
    lambda: fresh_prop().add_seed([(1, 1), (2, 2)]),
    E,
    r"point must be a single",
)

# voronoi_diagram and VoronoiDiagram
row("voronoi_diagram", "None", lambda: anigeo.voronoi_diagram(None), T, r"prop")
row("voronoi_diagram", "array", lambda: anigeo.voronoi_diagram(np.ones((4, 4))), T, r"prop")
row("VoronoiDiagram.edge_path", "no edge", lambda: vd(prop()).edge_path(0, 0), E, "edge")

# geodesic and path_length
geo = anigeo.geodesic
row("geodesic", "None", lambda: geo(None, (1, 1)), T, r"prop must be an anigeo.Propagation")
row("geodesic", "array", lambda: geo(np.ones((N, N)), (1, 1)), T, r"prop")
row("geodesic", "point off grid", lambda: geo(prop(), (1, 99)), E, r"point\[0\].*grid")
row("geodesic", "point nan", lambda: geo(prop(), (NAN, 1)), E, r"point\[0\].*finite")
row("geodesic", "step 0", lambda: geo(prop(), (1, 1), step=0), E, r"step")
row("geodesic", "step str", lambda: geo(prop(), (1, 1), step="a"), T, r"step")
row("geodesic", "seed 9", lambda: geo(prop(), (1, 1), seed=9), E, r"seed")
row("geodesic", "flow shape", lambda: geo(prop(), (1, 1), flow=np.ones((2, 2, 2))), E, "flow")
pl = anigeo.path_length
row("path_length", "path shape", lambda: pl(metric(), np.ones((3, 3))), E, r"path")
row("path_length", "metric None", lambda: pl(None, [(1, 1), (2, 2)]), T, r"metric")
row("path_length", "spacing -1", lambda: pl(metric(), [(1, 1), (2, 2)], spacing=-1), E, "spacing")
row("path_length", "path nan", lambda: pl(metric(), [(1, 1), (NAN, 2)]), E, r"path\[1\]")
row("path_length", "path off grid", lambda: pl(metric(), [(1, 1), (99, 2)]), E, r"path\[1\]")

# farthest_point_sampling
fps = anigeo.farthest_point_sampling
row("farthest_point_sampling", "metric", lambda: fps(EYE, 3), T, r"metric")
row("farthest_point_sampling", "count 0", lambda: fps(metric(), 0), E, r"count")
row("farthest_point_sampling", "count -3", lambda: fps(metric(), -3), E, r"count")
row("farthest_point_sampling", "count nan", lambda: fps(metric(), NAN), T, r"count")
row("farthest_point_sampling", "count 2.5", lambda: fps(metric(), 2.5), T, r"count")
row("farthest_point_sampling", "count > pixels", lambda: fps(metric(), N * N + 1), E, r"count")
row("farthest_point_sampling", "no stop", lambda: fps(metric()), E, r"count or max_distance")
row("farthest_point_sampling", "max_d nan", lambda: fps(metric(), max_distance=NAN), E, "max_dis")
row("farthest_point_sampling", "max_d -1", lambda: fps(metric(), max_distance=-1), E, r"max_dis")
row("farthest_point_sampling", "start off", lambda: fps(metric(), 3, start=(1, 99)), E, r"start")
row(
    "farthest_point_sampling",
    "start duplicate",
    lambda: fps(metric(), 3, start=[(2, 2), (2, 2)]),
    E,
    r"start\[1\]",
)
row(
    "farthest_point_sampling",
    "start masked",
    lambda: fps(metric(), 3, start=(1, 1), domain=np.arange(N * N).reshape(N, N) > 40),
    E,
    r"start\[0\].*domain",
)
row("farthest_point_sampling", "candidates", lambda: fps(metric(), 3, candidates="x"), E, "candid")
row("farthest_point_sampling", "spacing", lambda: fps(metric(), 3, spacing=-1), E, r"spacing")
row(
    "farthest_point_sampling",
    "domain empty",
    lambda: fps(metric(), 3, domain=np.zeros((N, N), bool)),
    E,
    r"domain is empty",
)

# group, Grouping, fragment_endpoints
grp = anigeo.group
P3 = [(2.0, 8.0), (8.0, 8.0), (13.0, 8.0)]
row("group", "image nan", lambda: grp(np.full((N, N), NAN), P3), E, r"image.*non-finite")
row("group", "image 3-D", lambda: grp(np.ones((N, N, 3)), P3), E, r"image must be a 2-D")
row("group", "image str", lambda: grp("img", P3), T, r"image")
row("group", "one point", lambda: grp(image(), P3[:1]), E, r"points.*at least two")
row(
    "group",
    "points dup, raise",
    lambda: grp(image(), [P3[0], P3[0]], close_points="raise"),
    E,
    r"points\[0\].*points\[1\]",
)
row("group", "close_points", lambda: grp(image(), P3, close_points="x"), E, r"close_points")
row("group", "fragments range", lambda: grp(image(), P3, fragments=[(0, 3)]), E, r"fragments\[0\]")
row("group", "fragments str", lambda: grp(image(), P3, fragments="ab"), E, r"fragments")
row("group", "fragments float", lambda: grp(image(), P3, fragments=[(0, 0.5)]), T, r"fragments")
row("group", "stop_rule", lambda: grp(image(), P3, stop_rule="often"), E, r"stop_rule")
row("group", "iso_kind", lambda: grp(image(), P3, iso_kind="x"), E, r"iso_kind")
row("group", "points nan", lambda: grp(image(), [P3[0], (NAN, 1)]), E, r"points\[1\].*finite")
row("group", "points off", lambda: grp(image(), [P3[0], (99, 1)]), E, r"points\[1\]")
row("group", "metric name", lambda: grp(image(), P3, metric="fancy"), E, r"metric must be")
row(
    "group",
    "metric shape",
    lambda: grp(image(), P3, metric=Metric.constant(EYE, (5, 5))),
    E,
    r"metric has shape",
)
row("group", "sigma -1", lambda: grp(image(), P3, sigma=-1), E, r"sigma")
row("group", "eps 2", lambda: grp(image(), P3, eps=2), E, r"eps")
row("group", "spacing nan", lambda: grp(image(), P3, spacing=NAN), E, r"spacing")
row("group", "spacing tiny", lambda: grp(image(), P3, spacing=1e-200), E, r"spacing")
row("group", "stop_ratio -1", lambda: grp(image(), P3, stop_ratio=-1), E, r"stop_ratio")
fe = anigeo.fragment_endpoints
row("fragment_endpoints", "sigma -1", lambda: fe(image(), sigma=-1), E, r"sigma")
row("fragment_endpoints", "sigma nan", lambda: fe(image(), sigma=NAN), E, r"sigma")
row("fragment_endpoints", "sigma str", lambda: fe(image(), sigma="a"), T, r"sigma")
row("fragment_endpoints", "threshold nan", lambda: fe(image(), threshold=NAN), E, r"threshold")
row("fragment_endpoints", "min_size -1", lambda: fe(image(), min_size=-1), E, r"min_size")
row("fragment_endpoints", "tensor_sigma 0", lambda: fe(image(), tensor_sigma=0), E, "tensor_sig")
row("fragment_endpoints", "eps 1", lambda: fe(image(), source="confidence", eps=1), E, r"eps")
row("fragment_endpoints", "source", lambda: fe(image(), source="x"), E, r"source")
row("fragment_endpoints", "image 1-D", lambda: fe(np.ones(9)), E, r"image")
row("fragment_endpoints", "image inf", lambda: fe(np.full((N, N), INF)), E, r"image")

# Domain
fp = Domain.from_polygons
row("Domain.from_mask", "empty", lambda: Domain.from_mask(np.zeros((5, 5), bool)), E, r"mask")
row("Domain.from_mask", "float", lambda: Domain.from_mask(np.full((5, 5), 0.5)), T, r"mask")
row("Domain.from_mask", "1-D", lambda: Domain.from_mask(np.ones(5, bool)), E, r"mask.*2-D")
row(
    "Domain.from_mask",
    "spacing",
    lambda: Domain.from_mask(np.ones((5, 5), bool), spacing=-1),
    E,
    "spac",
)
row("Domain.from_polygons", "2 vertices", lambda: fp([[(1, 1), (5, 5)]], (N, N)), E, r"rings\[0\]")
row("Domain.from_polygons", "nan", lambda: fp([[(1, 1), (NAN, 5), (5, 1)]], (N, N)), E, "rings")
row("Domain.from_polygons", "collinear", lambda: fp([[(1, 1), (2, 2), (3, 3)]], (N, N)), E, "area")
row("Domain.from_polygons", "off grid", lambda: fp([[(1, 1), (1, 40), (5, 5)]], (N, N)), E, "grid")
row("Domain.from_polygons", "duplicate", lambda: fp([SQ, SQ], (N, N)), E, r"rings\[1\] duplicat")
row(
    "Domain.from_polygons",
    "touching",
    lambda: fp([SQ, [(12, 4), (14, 4), (14, 6), (12, 6)]], (N, N)),
    E,
    r"rings\[0\] touches rings\[1\]",
)
row(
    "Domain.from_polygons",
    "crossing",
    lambda: fp([SQ, [(6, 6), (14, 6), (14, 14), (6, 14)]], (N, N)),
    E,
    r"rings\[0\] crosses rings\[1\]",
)
row(
    "Domain.from_polygons",
    "self-crossing",
    lambda: fp([[(1, 1), (12, 12), (1, 10), (10, 1)]], (N, N)),
    E,
    r"rings\[0\] crosses itself",
)
row("Domain.from_polygons", "empty", lambda: fp([], (N, N)), E, r"rings is empty")
row("Domain.from_polygons", "ring shape", lambda: fp([[(1, 1, 1)] * 3], (N, N)), E, r"rings\[0\]")
row("Domain.from_polygons", "shape", lambda: fp([SQ], (1, N)), E, r"shape")
row("Domain.from_polygons", "shape str", lambda: fp([SQ], "big"), T, r"shape")
row("Domain.from_polygons", "spacing", lambda: fp([SQ], (N, N), spacing=1e-200), E, r"spacing")
row("Domain.from_polygons", "smooth", lambda: fp([SQ], (N, N), smooth=[3]), E, r"smooth")

# mesh, Mesh, mesh_quality
me = anigeo.mesh
row("mesh", "domain", lambda: me(metric(), "square"), T, r"domain must be")
row("mesh", "metric", lambda: me(EYE, domain()), T, r"metric must be")
row("mesh", "metric shape", lambda: me(Metric.constant(EYE, (5, 5)), domain()), E, "metric has")
row("mesh", "size -1", lambda: me(metric(), domain(), size=-1), E, r"size")
row("mesh", "size nan", lambda: me(metric(), domain(), size=NAN), E, r"size")
row("mesh", "size str", lambda: me(metric(), domain(), size="huge"), E, r"size")
row("mesh", "size unresolved", lambda: me(metric(), domain(), size=0.5), E, r"size=0.5 is below")
row("mesh", "rho 0.2", lambda: me(metric(), domain(), rho=0.2), E, r"rho")
row("mesh", "rho nan", lambda: me(metric(), domain(), rho=NAN), E, r"rho")
row("mesh", "max_distance 0", lambda: me(metric(), domain(), max_distance=0), E, r"max_distance")
row("mesh", "max_points 2", lambda: me(metric(), domain(), max_points=2), E, r"max_points")
row("mesh", "time_limit -1", lambda: me(metric(), domain(), time_limit=-1), E, r"time_limit")
row("mesh", "smooth -1", lambda: me(metric(), domain(), size=4, smooth=-1), E, r"smooth")
row("mesh", "boundary_tol 0", lambda: me(metric(), domain(), boundary_tol=0), E, "boundary_tol")
row("MeshOptions", "rho 0.3", lambda: anigeo.MeshOptions(rho=0.3), E, r"rho")
mq = anigeo.mesh_quality
row("mesh_quality", "metric shape", lambda: mq(a_mesh(), Metric.constant(EYE, (5, 5))), E, "metr")
row("mesh_quality", "metric str", lambda: mq(a_mesh(), "metric"), T, r"metric")
row("mesh_quality", "mesh None", lambda: mq(None, metric()), T, r"mesh")
row("mesh_quality", "triangles empty", lambda: mq(([(0, 0)], np.empty((0, 3), int)), EYE), E, "tri")
row("mesh_quality", "index", lambda: mq(([(0, 0), (1, 0), (0, 1)], [(0, 1, 5)]), EYE), E, "trian")
row(
    "mesh_quality", "points nan", lambda: mq(([(0, 0), (NAN, 0), (0, 1)], [(0, 1, 2)]), EYE), E, "p"
)
row(
    "mesh_quality",
    "off grid",
    lambda: mq(([(0, 0), (99, 0), (0, 1)], [(0, 1, 2)]), metric()),
    E,
    r"outside the metric's grid",
)
row("Mesh.write", "extension", lambda: a_mesh().write("/tmp/anigeo-bad.xyz"), E, r"extension")

# metric design
dsn = anigeo
row("structure_tensor", "nan", lambda: dsn.structure_tensor(np.full((N, N), NAN)), E, r"image")
row("structure_tensor", "sigma -1", lambda: dsn.structure_tensor(image(), sigma=-1), E, r"sigma")
row("structure_tensor", "str", lambda: dsn.structure_tensor("img"), T, r"image")
row("confidence_region", "not field", lambda: dsn.confidence_region(np.ones((N, N))), T, r"T")
row(
    "confidence_region",
    "eps 2",
    lambda: dsn.confidence_region(dsn.structure_tensor(image()), eps=2),
    E,
    r"eps",
)
row("complete_tensor_field", "T", lambda: dsn.complete_tensor_field(None, None), T, r"T")
row(
    "complete_tensor_field",
    "region empty",
    lambda: dsn.complete_tensor_field(metric(), np.zeros((N, N), bool)),
    E,
    r"region is empty",
)
row(
    "complete_tensor_field",
    "region shape",
    lambda: dsn.complete_tensor_field(metric(), np.ones((3, 3), bool)),
    E,
    r"region has shape",
)
row(
    "complete_tensor_field",
    "solver",
    lambda: dsn.complete_tensor_field(metric(), np.ones((N, N), bool), solver="x"),
    E,
    r"solver",
)
row("eigen_mapping", "eta -1", lambda: dsn.eigen_mapping(metric(), -1), E, r"eta")
row("eigen_mapping", "T", lambda: dsn.eigen_mapping(np.ones((N, N)), 0.1), T, r"T")
row("grouping_metric", "flat", lambda: dsn.grouping_metric(np.ones((N, N))), E, r"image is flat")
row("grouping_metric", "eps nan", lambda: dsn.grouping_metric(image(), eps=NAN), E, r"eps")
row("isotropic_image_metric", "kind", lambda: dsn.isotropic_image_metric(image(), kind="x"), E, "k")
row(
    "isotropic_image_metric",
    "floor 0",
    lambda: dsn.isotropic_image_metric(image(), floor=0),
    E,
    r"floor",
)
row(
    "image_size_metric",
    "h order",
    lambda: dsn.image_size_metric(image(), h_min=5, h_max=1),
    E,
    "h_max",
)
row("image_size_metric", "h_min 0", lambda: dsn.image_size_metric(image(), h_min=0), E, "h_min")
row("image_size_metric", "1d", lambda: dsn.image_size_metric(np.ones(5)), E, "image")
row(
    "width_bounded_metric",
    "metric",
    lambda: dsn.width_bounded_metric(np.eye(2), np.ones((N, N), bool)),
    T,
    r"metric must be",
)
row(
    "width_bounded_metric",
    "shape",
    lambda: dsn.width_bounded_metric(metric(), np.ones((N, N + 1), bool)),
    E,
    r"mask has shape",
)
row(
    "width_bounded_metric",
    "across nan",
    lambda: dsn.width_bounded_metric(metric(), np.ones((N, N), bool), across=NAN),
    E,
    r"across",
)
row(
    "mesh",
    "min_across 0",
    lambda: me(metric(), domain(), size="unit", min_across=0),
    E,
    r"min_across",
)
row("medial_axis_metric", "empty", lambda: dsn.medial_axis_metric(np.zeros((N, N), bool)), E, "ma")
row(
    "medial_axis_metric",
    "aspect 0.5",
    lambda: dsn.medial_axis_metric(np.ones((N, N), bool), aspect=0.5),
    E,
    r"aspect",
)
row(
    "medial_axis_metric",
    "scale_axis 0.5",
    lambda: dsn.medial_axis_metric(np.ones((N, N), bool), scale_axis=0.5),
    E,
    r"scale_axis",
)
row(
    "medial_axis_metric",
    "scale_axis nan",
    lambda: dsn.medial_axis_metric(np.ones((N, N), bool), scale_axis=NAN),
    E,
    r"scale_axis",
)
row(
    "boundary_distance_metric",
    "h_max < h_min",
    lambda: dsn.boundary_distance_metric(np.ones((N, N), bool), h_min=4, h_max=2),
    E,
    r"h_max",
)
row(
    "boundary_distance_metric",
    "mask float",
    lambda: dsn.boundary_distance_metric(np.full((N, N), 0.5)),
    T,
    r"mask",
)
row("surface_metric", "nan", lambda: dsn.surface_metric(np.full((N, N), NAN)), E, r"z")
row("surface_metric", "spacing", lambda: dsn.surface_metric(image(), spacing=1e-200), E, "spacing")
row("surface_metric", "spacing 0", lambda: dsn.surface_metric(image(), spacing=0), E, r"spacing")
row(
    "parametric_surface_metric",
    "shape",
    lambda: dsn.parametric_surface_metric(np.ones((N, N, 2))),
    E,
    r"X must have shape",
)
row(
    "parametric_surface_metric",
    "singular",
    lambda: dsn.parametric_surface_metric(np.ones((N, N, 3))),
    E,
    r"X is a singular",
)

# anigeo.plot
ap = anigeo.plot
row("plot.distance", "None", lambda: ap.distance(None), T, r"prop must be")
row("plot.distance", "background", lambda: ap.distance(prop(), background=np.ones(3)), E, "backg")
row("plot.boundaries", "1-D", lambda: ap.boundaries(np.ones(5, int)), E, r"labels")
row("plot.boundaries", "float", lambda: ap.boundaries(np.full((4, 4), 0.5)), T, r"labels")
row("plot.save_figure", "not a figure", lambda: ap.save_figure(None, "/tmp/x.png"), T, r"fig")
row("plot.subplots", "rows 0", lambda: ap.subplots(0), E, r"rows")
row("plot.mesh", "None", lambda: ap.mesh(None), T, r"mesh must be")
row("plot.mesh", "ellipses -1", lambda: ap.mesh(a_mesh(), metric=metric(), ellipses=-1), E, "ell")
row("plot.tensors", "array", lambda: ap.tensors(np.ones((N, N))), T, r"field must be")
row("plot.tensors", "step 0", lambda: ap.tensors(metric(), step=0), E, r"step")
row("plot.tensors", "normalize", lambda: ap.tensors(metric(), normalize="x"), E, r"normalize")
row("plot.grouping_overlay", "None", lambda: ap.grouping_overlay(None), T, r"grouping must be")
row("plot.grouping_figure", "None", lambda: ap.grouping_figure(None, image()), T, r"grouping must")
row(
    "plot.grouping_figure",
    "dpi 1",
    lambda: ap.grouping_figure(a_grouping(), image(), dpi=1),
    E,
    r"dpi must lie in",
)
row("plot.delaunay_graph", "None", lambda: ap.delaunay_graph(None), T, r"diagram must be")
row(
    "plot.delaunay_graph",
    "labels shape",
    lambda: ap.delaunay_graph(vd(prop()), labels=np.zeros((3, 3), int)),
    E,
    r"labels",
)


# batch: every one fails before any input runs (no output folder is made)
ba = anigeo.batch
row("batch", "command", lambda: ba("shade", "x.png", "out", workers=0), E, r"command must be one")
row("batch", "workers -1", lambda: ba("mesh", "x.png", "out", workers=-1), E, r"workers must be")
row(
    "batch",
    "option",
    lambda: ba("mesh", "x.png", "out", workers=0, colour=1),
    T,
    r"no option colour",
)
row(
    "batch", "pattern", lambda: ba("mesh", "no/such/*.png", "out", workers=0), E, r"matches no file"
)
row("batch", "format", lambda: ba("mesh", "x.png", "out", workers=0, format="xyz"), E, r"\.xyz")
row("batch", "seed", lambda: ba("distance", "x.png", "out", workers=0), E, r"at least one seed")
row("batch", "both", lambda: ba("mesh", "x", "o", workers=2, scheduler="tcp://h:1"), E, r"not both")


@pytest.mark.parametrize("func, call, exc, match", R)
def test_bad_input(func, call, exc, match):
    try:
        with pytest.raises(exc, match=match):
            call()
    finally:
        plt.close("all")


# --------------------------------------------------------------------------- accepted
def test_accepted_inputs():
    """Hostile-looking inputs with a documented, correct answer rather than an error."""
    # Duplicate points and points closer than 0.5 px merge into one node.
    g = anigeo.group(image(), [P3[0], P3[0], P3[1], (8.2, 8.1)], metric="euclidean")
    assert g.nodes.tolist() == [0, 0, 1, 1] and g.degree().max() <= 2
    # A flat image has no orientation: the anisotropic metric becomes isotropic.
    with pytest.warns(anigeo.grouping.OrientationWarning, match="isotropic"):
        g = anigeo.group(np.zeros((N, N)), P3)
    assert g.design.isotropic_share == 1.0 and len(g.curves) == 1
    # A disconnected domain: the part without a seed is unreached (inf, label -1).
    dom = np.ones((N, N), bool)
    dom[:, 7:9] = False
    p = anigeo.fast_marching(metric(), [(3.0, 3.0)], domain=dom)
    assert np.isinf(p.distance[:, 9:]).all() and (p.labels[:, 9:] == -1).all()
    assert np.isfinite(p.distance[:, :7]).all()
    # ... and sampling still puts a seed in every part.
    s = anigeo.farthest_point_sampling(metric(), 2, domain=dom, start=(3.0, 3.0))
    assert (s.seeds[:, 1] > 8).sum() == 1
    # A one-pixel domain: the seed there has distance 0, everything else is inf.
    one = np.zeros((N, N), bool)
    one[5, 5] = True
    p = anigeo.fast_marching(metric(), [(5.0, 5.0)], domain=one)
    assert p.distance[5, 5] == 0 and np.isinf(p.distance).sum() == N * N - 1
    assert anigeo.farthest_point_sampling(metric(), 1, domain=one).n_seeds == 1
    with pytest.raises(ValueError, match=r"count=2 is more than the 1 pixels"):
        anigeo.farthest_point_sampling(metric(), 2, domain=one)
    # A 0/1 integer mask is a mask.
    p = anigeo.fast_marching(metric(), [(1.0, 1.0)], domain=np.ones((N, N), int))
    assert np.isfinite(p.distance).all()
    # stop_value = 0 and inf are the documented ends of the range.
    assert np.isfinite(anigeo.fast_marching(metric(), [(1, 1)], stop_value=np.inf).distance).all()
    assert anigeo.fast_marching(metric(), [(1, 1)], stop_value=0).distance[1, 1] == 0
    # Extreme but valid spacings scale the distances exactly.
    for h in (1e-12, 1e12):
        p = anigeo.fast_marching(metric(), [(0, 0)], spacing=h, factoring=0)
        ref = anigeo.fast_marching(metric(), [(0, 0)], factoring=0)
        np.testing.assert_allclose(p.distance / h, ref.distance, rtol=1e-6)
    # Seeds between pixel centres are valid.
    assert anigeo.fast_marching(metric(), [(2.5, 3.25)]).distance.min() >= 0
    # A size resolved on part of the domain only: a mesh, a warning and the share.
    ii, jj = np.mgrid[0:N, 0:N]
    half = Metric.isotropic(np.where(jj < 7, 1.0, 0.1))
    with pytest.warns(RuntimeWarning, match=r"size=0.5 is below a pixel on \d+"):
        m = anigeo.mesh(half, domain(), size=0.5)
    share = np.mean(jj[domain().mask] < 7)
    assert m.stats.size_unresolved == pytest.approx(share)
    assert anigeo.mesh(metric(), domain(), size=4.0).stats.size_unresolved == 0.0
    # fragment_endpoints with sigma=0 (no smoothing) is allowed.
    assert anigeo.fragment_endpoints(image(), sigma=0).shape[1] == 2


def test_table_covers_every_public_function():
    names = {p.values[0].split(".")[0] for p in R}
    names |= {p.values[0] for p in R}
    results = {"Curve", "Grouping", "Propagation", "VoronoiDiagram", "MeshStats", "MeshQuality"}
    results |= {"BatchReport", "BatchEntry"}
    exported = set(anigeo.__all__) - results
    exported |= {"Propagation.add_seed", "VoronoiDiagram.edge_path", "Mesh.write"}
    exported |= {f"plot.{n}" for n in anigeo.plot.__all__}
    missing = sorted(exported - names)
    assert not missing, f"no bad-input row for {missing}"
