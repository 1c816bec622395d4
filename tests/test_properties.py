"""Property suite of issue 10: random SPD fields, masks, seeds, polygons and images.

The cases and checks live in ``tests/properties.py`` (shared with
``benchmarks/fuzz.py``, which runs 10,000 of them); here hypothesis draws the
same parameter dictionaries (``Space.strategy``) and every property of a case
must hold. A failure message names the property and the first bad pixel or
element; the falsifying parameters replay the case with
``python benchmarks/fuzz.py --replay FAMILY 'PARAMS'``.

Budget: about 60-90 s on one core in CI (derandomised, tests/conftest.py).
"""

from __future__ import annotations

import properties as P
from hypothesis import HealthCheck, Phase, given, settings

SLOW = [HealthCheck.too_slow, HealthCheck.data_too_large]
NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]


def assert_properties(family: str, params: dict) -> None:
    res = P.run_case(family, params)
    failed = {k: v for k, v in res.items() if v is not None}
    assert not failed, f"{family} {params}: {failed}"


@settings(max_examples=150, deadline=None, suppress_health_check=SLOW)
@given(P.FM_SPACE.strategy())
def test_fast_marching(params):
    """U ≥ 0, 0 at centred seeds, labels, geometric bounds; one or several seeds,
    factorised (default) or not, smooth / piecewise / per-pixel fields to ratio 100."""
    assert_properties("fm", params)


@settings(max_examples=60, deadline=None, suppress_health_check=SLOW)
@given(P.LOCAL_SPACE.strategy())
def test_local_update_and_undo(params):
    """add_seed equals a full recompute (1e-9), its labels are consistent, undo is exact."""
    assert_properties("local", params)


@settings(max_examples=80, deadline=None, suppress_health_check=SLOW)
@given(P.GEO_SPACE.strategy())
def test_geodesic(params):
    """Geodesics stay in the domain and their metric length matches U(target)."""
    assert_properties("geo", params)


# Shrinking a sampling failure reruns large counts (50 s): report the drawn case.
@settings(max_examples=60, deadline=None, suppress_health_check=SLOW, phases=NO_SHRINK)
@given(P.SAMPLING_SPACE.strategy())
def test_farthest_point_sampling(params):
    """Exactly count distinct seeds in the domain, or a ValueError naming count."""
    assert_properties("sampling", params)


@settings(max_examples=80, deadline=None, suppress_health_check=SLOW)
@given(P.DOMAIN_SPACE.strategy())
def test_domain_from_polygons(params):
    """Valid rings give the true components, holes and area; duplicate, touching or
    crossing rings a ValueError."""
    assert_properties("domain", params)


@settings(max_examples=40, deadline=None, suppress_health_check=SLOW)
@given(P.GROUP_SPACE.strategy())
def test_grouping(params):
    """Random valid scenes never raise (dashes, dots, flat images, close points,
    fragments, every stopping rule); degree ≤ 2, fragments kept, no crossing paths."""
    assert_properties("group", params)


# Meshes cost a second or more each: few examples, and no shrinking (a failing
# case is printed as drawn and replays with benchmarks/fuzz.py --replay mesh).
@settings(max_examples=12, deadline=None, suppress_health_check=SLOW, phases=NO_SHRINK)
@given(P.MESH_SPACE.strategy())
def test_mesh(params):
    """Meshes of random polygons and masks under random metrics pass the independent
    validity test (tests/mesh_validity.py) and the mesher terminates."""
    assert_properties("mesh", params)
