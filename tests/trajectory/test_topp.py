"""The project's TOPP-RA against toppra (the reference implementation) on the same path, grid
and limits, and its two-variable stage solver against scipy's linprog (HiGHS)."""

import itertools
import logging

import numpy as np
import pytest
import toppra.algorithm
import toppra.constraint
from scipy.optimize import linprog

from trajectory import InfeasibleTrajectoryError, Limits
from trajectory.path import BlendedPath
from trajectory.reachability import (
    BOX,
    FORWARD_FAILED,
    OK,
    UNCONTROLLABLE,
    controllable_sets,
    forward_pass,
    lp2_max,
)
from trajectory.timed_path import TimedPath
from trajectory.topp import cusp_cuts, make_grid, topp_ra

INTERP = toppra.constraint.DiscretizationType.Interpolation
SD_RTOL = 1e-6  # both solve the same linear programs exactly up to rounding tolerances


class ToppraPath:
    """A BlendedPath seen as toppra's geometric path (its ``[lo, hi]`` part)."""

    def __init__(self, path: BlendedPath, lo: float, hi: float) -> None:
        self.path, self.path_interval, self.dof = path, np.array([lo, hi]), path.dof

    def __call__(self, s, order=0):
        return self.path(s, order)

    def eval(self, s):
        return self.path(s, 0)

    def evald(self, s):
        return self.path(s, 1)

    def evaldd(self, s):
        return self.path(s, 2)


def toppra_reference(path, limits, grid, inverse_dynamics=None):
    """sd at ``grid`` from toppra's own constraint classes (seidel solver), cut at cusps."""
    logging.getLogger("toppra").setLevel(logging.ERROR)
    v, a = limits.max_velocity, limits.max_acceleration
    cons = [toppra.constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
            toppra.constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1), INTERP)]
    if inverse_dynamics is not None:
        e = limits.max_effort

        def one(q, qd, qdd):  # toppra calls the dynamics one configuration at a time
            return inverse_dynamics(q[None], qd[None], qdd[None])[0]

        cons.append(toppra.constraint.JointTorqueConstraint(
            one, np.stack([-e, e], axis=1), np.zeros(len(e)), INTERP))
    sd = np.zeros(len(grid))
    for lo, hi in itertools.pairwise(cusp_cuts(path, grid)):
        algo = toppra.algorithm.TOPPRA(cons, ToppraPath(path, grid[lo], grid[hi]),
                                       gridpoints=grid[lo:hi + 1], solver_wrapper="seidel")
        _, part, _ = algo.compute_parameterization(0.0, 0.0)
        sd[lo + 1:hi] = part[1:-1]
    return sd


@pytest.mark.parametrize(("n", "seed"), [(3, 1), (10, 2), (30, 0), (30, 11), (60, 5)])
def test_velocity_acceleration_matches_toppra(arm, walk, n, seed):
    path = BlendedPath(walk(arm, n, seed), 5e-3)
    grid = make_grid(path)
    limits = Limits(arm.max_velocity, arm.max_acceleration)
    ours = topp_ra(path, limits, grid)
    ref = toppra_reference(path, limits, grid)
    np.testing.assert_allclose(ours, ref, rtol=SD_RTOL, atol=1e-9)
    assert TimedPath(path, grid, ours).duration == pytest.approx(
        TimedPath(path, grid, ref).duration, rel=SD_RTOL)


def test_effort_limits_match_toppra(arm, walk, toy_dynamics):
    path = BlendedPath(walk(arm, 12, 3), 1e-2)
    grid = make_grid(path)
    # efforts bind: just above the largest static load on the path
    load = np.abs(toy_dynamics.gravity(path(grid))).max(axis=0)
    limits = Limits(arm.max_velocity, arm.max_acceleration, max_effort=1.3 * load + 50.0)
    ours = topp_ra(path, limits, grid, toy_dynamics)
    ref = toppra_reference(path, limits, grid, toy_dynamics)
    free = topp_ra(path, Limits(arm.max_velocity, arm.max_acceleration), grid)
    assert TimedPath(path, grid, ours).duration > 1.1 * TimedPath(path, grid, free).duration
    np.testing.assert_allclose(ours, ref, rtol=SD_RTOL, atol=1e-9)


def test_a_path_with_reversals_matches_toppra_and_stops_at_the_cusps():
    w = np.cumsum(np.random.default_rng(7).choice([-1, 0, 1], size=(33, 2)) * 0.1, axis=0)
    w = w[np.concatenate([[True], np.any(np.diff(w, axis=0) != 0.0, axis=1)])]
    path = BlendedPath(w, 3e-3)
    assert len(path.cusps) > 0
    grid = make_grid(path)
    limits = Limits(np.full(2, 1.5), np.full(2, 2.0))
    ours = topp_ra(path, limits, grid)
    np.testing.assert_allclose(ours, toppra_reference(path, limits, grid), rtol=SD_RTOL,
                               atol=1e-9)
    for c in path.cusps:
        assert ours[np.argmin(np.abs(grid - c))] == 0.0


def test_effort_limit_below_the_static_load_is_infeasible(arm, walk, toy_dynamics):
    path = BlendedPath(walk(arm, 5, 0), 1e-2)
    load = np.abs(toy_dynamics.gravity(path(make_grid(path)))).max(axis=0)
    limits = Limits(arm.max_velocity, arm.max_acceleration, max_effort=0.5 * load + 1.0)
    with pytest.raises(InfeasibleTrajectoryError, match="static load"):
        topp_ra(path, limits, make_grid(path), toy_dynamics)


def _random_lp(rng, m):
    """Rows of a random 2-variable LP, the box first (as lp2_max requires)."""
    box = np.array([[1.0, 0.0, -BOX], [-1.0, 0.0, -BOX], [0.0, 1.0, -BOX], [0.0, -1.0, 0.0]])
    rows = rng.normal(size=(m, 3))
    rows[:, 2] = rng.uniform(-2.0, 0.5, size=m)  # mostly containing the origin
    if m > 2:
        rows[rng.integers(m), :2] = 0.0  # a degenerate row (0 <= -c)
        rows[rng.integers(m), 1] = 0.0  # a row that bounds u alone
    return np.vstack([box, rows])


@pytest.mark.parametrize("seed", range(40))
def test_stage_solver_matches_linprog(seed):
    rng = np.random.default_rng(seed)
    rows = _random_lp(rng, int(rng.integers(1, 30)))
    for cu, cx in ((0.0, 1.0), (0.0, -1.0), tuple(rng.normal(size=2))):
        ok, u, x = lp2_max(cu, cx, *(np.ascontiguousarray(r) for r in rows.T), len(rows))
        ref = linprog([-cu, -cx], A_ub=rows[:, :2], b_ub=-rows[:, 2],
                      bounds=[(None, None), (None, None)], method="highs")
        assert ok == (ref.status == 0), (ok, ref.message)
        if ok:
            assert np.all(rows[:, :2] @ [u, x] + rows[:, 2] <= 1e-7 * (1 + abs(u) + abs(x)))
            assert cu * u + cx * x == pytest.approx(-ref.fun, rel=1e-9, abs=1e-6)


def test_an_impossible_stage_is_reported_with_its_index():
    n, m = 6, 2
    A, B = np.ones((n, m)), np.zeros((n, m))
    C = np.full((n, m), -1.0)  # |u| <= 1 ...
    A[3, 1], C[3, 1] = 0.0, 1.0  # ... except stage 3, which demands 0 u + 1 <= 0
    status, stage, _ = controllable_sets(A, B, C, np.full(n + 1, 4.0), np.full(n, 0.1))
    assert (status, stage) == (UNCONTROLLABLE, 3)
    C[3, 1] = -1.0
    status, _, K = controllable_sets(A, B, C, np.full(n + 1, 4.0), np.full(n, 0.1))
    assert status == OK and np.all(K[:, 0] == 0.0) and np.all(K[:-1, 1] > 0.0)
    K[0, 0] = 1.0  # a start at rest outside K_0
    assert forward_pass(A, B, C, np.full(n + 1, 4.0), np.full(n, 0.1), K)[0] == FORWARD_FAILED
