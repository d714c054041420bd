"""The spec: limits, home posture, Eq. (9) constants, and the derived inertial parameters."""

import math

import numpy as np
import pytest

from redarm_gym.robot import RedArm, spec
from redarm_gym.robot.spec import Capsule, LinkSpec, inertial


def test_limits_and_home_posture(arm: RedArm) -> None:
    assert np.all(arm.lower < arm.upper)
    assert bool(arm.within_limits(arm.q_home))
    for a in (arm.max_velocity, arm.max_acceleration, arm.max_jerk, arm.max_effort):
        assert a.shape == (6,) and np.all(a > 0)


DEG, MM = math.pi / 180.0, 1e-3


def test_joint_limits_match_table_1(arm: RedArm) -> None:
    """Table 1's ranges, typed in the paper's units (deg, mm) and converted here."""
    lower = [-45 * DEG, -135 * DEG, 325 * MM, 2950 * MM, 0 * DEG, -360 * DEG]
    upper = [45 * DEG, -90 * DEG, 2625 * MM, 5700 * MM, 90 * DEG, 360 * DEG]
    np.testing.assert_allclose(arm.lower, lower, rtol=0, atol=1e-12)
    np.testing.assert_allclose(arm.upper, upper, rtol=0, atol=1e-12)


def test_dh_constants_match_table_1() -> None:
    """Table 1: d1 = 1630, d2 = 825, d6 = -1330 mm; alpha_{i-1} = 0, -90, -90, 0, 90, 90 deg;
    every a_{i-1} = 0; prismatic d3, d4 with theta = 0."""
    types = [j.type for j in spec.JOINTS]
    assert types == [spec.JointType.REVOLUTE, spec.JointType.REVOLUTE, spec.JointType.PRISMATIC,
                     spec.JointType.PRISMATIC, spec.JointType.REVOLUTE, spec.JointType.REVOLUTE]
    np.testing.assert_allclose([j.d for j in spec.JOINTS],
                               [1630 * MM, 825 * MM, 0.0, 0.0, 0.0, -1330 * MM], atol=1e-12)
    np.testing.assert_allclose([j.alpha_prev for j in spec.JOINTS],
                               [0.0, -90 * DEG, -90 * DEG, 0.0, 90 * DEG, 90 * DEG], atol=1e-12)
    np.testing.assert_allclose([j.a_prev for j in spec.JOINTS], 0.0, atol=0)
    np.testing.assert_allclose([j.theta for j in spec.JOINTS], 0.0, atol=0)


def test_eq_9_constants() -> None:
    """Eq. (9): initial d3 = 1475, d4 = 3825 mm (S = 5300 mm), S in [3275, 7325] mm, travels
    2300 and 1750 mm."""
    assert spec.D3_INITIAL == pytest.approx(1475 * MM)
    assert spec.D4_INITIAL == pytest.approx(3825 * MM)
    assert spec.S_INITIAL == pytest.approx(5300 * MM)
    assert spec.S_RULE_MIN == pytest.approx(3275 * MM)
    assert spec.S_RULE_MAX == pytest.approx(7325 * MM)
    assert spec.D3_TRAVEL == pytest.approx(2300 * MM)
    assert spec.D4_TRAVEL == pytest.approx(1750 * MM)
    np.testing.assert_allclose(spec.Q_HOME[2:4], [1475 * MM, 3825 * MM], atol=1e-12)


def test_eq_9_rule_is_consistent_with_the_limits(arm: RedArm) -> None:
    """S's range spans the two travels and starts at the sum of the prismatic lower limits."""
    assert spec.S_RULE_MAX - spec.S_RULE_MIN == pytest.approx(spec.D3_TRAVEL + spec.D4_TRAVEL)
    assert spec.S_RULE_MIN == pytest.approx(arm.lower[2] + arm.lower[3])


def test_inertial_of_one_capsule_is_the_solid_cylinder() -> None:
    m, r, length = 120.0, 0.2, 3.0
    com, inertia = inertial(LinkSpec("x", m, (Capsule((1.0, 0.0, 0.0), (1.0, length, 0.0), r),)))
    np.testing.assert_allclose(com, (1.0, length / 2, 0.0))
    transverse = m * (3 * r**2 + length**2) / 12
    np.testing.assert_allclose(inertia, np.diag([transverse, m * r**2 / 2, transverse]),
                               atol=1e-12)


def test_inertial_of_two_capsules_by_parallel_axes() -> None:
    """An L of two equal cylinders: mass shares by volume, Steiner terms about the joint CoM."""
    r, a, m = 0.1, 2.0, 10.0
    link = LinkSpec("l", m, (Capsule((0, 0, 0), (a, 0, 0), r), Capsule((0, 0, 0), (0, 0, a), r)))
    com, inertia = inertial(link)
    np.testing.assert_allclose(com, (a / 4, 0.0, a / 4))
    h = m / 2
    ax, tr = h * r**2 / 2, h * (3 * r**2 + a**2) / 12
    c1, c2 = np.array([a / 2, 0, 0]) - com, np.array([0, 0, a / 2]) - com
    steiner = sum(h * (c @ c * np.eye(3) - np.outer(c, c)) for c in (c1, c2))
    expected = np.diag([ax, tr, tr]) + np.diag([tr, tr, ax]) + steiner
    np.testing.assert_allclose(inertia, expected, atol=1e-12)


@pytest.mark.parametrize("link", spec.LINKS, ids=lambda link: link.name)
def test_link_inertias_are_physical(link: LinkSpec) -> None:
    com, inertia = inertial(link)
    moments = np.linalg.eigvalsh(inertia)
    assert link.mass > 0 and np.all(moments > 0)
    # triangle inequality of principal moments
    assert moments[0] + moments[1] >= moments[2] - 1e-9
    # the centre of mass lies within the capsules' bounding box
    pts = np.array([p for c in link.capsules for p in (c.p0, c.p1)])
    assert np.all(com >= pts.min(0) - 1e-12) and np.all(com <= pts.max(0) + 1e-12)
    assert math.isfinite(float(np.sum(inertia)))
