"""Harmony memory (Eq. (13)) update and improvisation (Eqs. (14)-(15))."""

from __future__ import annotations

import numpy as np

from planners.harmony import HarmonyMemory


def test_memory_keeps_the_hms_best_feasible():
    rng = np.random.default_rng(0)
    hms, dim = 5, 3
    memory = HarmonyMemory(hms, dim)
    xs = rng.normal(size=(200, dim))
    fs = rng.uniform(size=200)
    feasible = rng.random(200) < 0.6
    for x, f, ok in zip(xs, fs, feasible, strict=True):
        memory.consider(x, f, ok)
    expected = np.sort(fs[feasible])[:hms]
    np.testing.assert_allclose(np.sort(memory.fitness), expected)
    # The stored harmonies are the ones that produced those values.
    for x, f in zip(memory.harmonies, memory.fitness, strict=True):
        i = int(np.flatnonzero(fs == f)[0])
        np.testing.assert_array_equal(x, xs[i])
        assert feasible[i]
    assert memory.best_fitness == expected[0]


def test_infeasible_never_enters_and_worse_never_replaces():
    memory = HarmonyMemory(2, 1)
    assert not memory.consider([0.0], 0.0, feasible=False)
    assert memory.consider([1.0], 1.0) and memory.consider([2.0], 2.0)
    assert not memory.consider([3.0], 3.0)  # worse than the worst
    assert memory.consider([0.5], 0.5)  # replaces the worst (2.0)
    np.testing.assert_allclose(sorted(memory.fitness), [0.5, 1.0])


def test_improvise_hmcr_one_par_zero_only_recombines_memory():
    rng = np.random.default_rng(1)
    memory = HarmonyMemory(4, 3)
    for k in range(4):
        memory.consider(np.full(3, float(k)), float(k))
    x = memory.improvise(rng, np.full(3, -10.0), np.full(3, 10.0), hmcr=1.0, par=0.0,
                         bw=1.0, n=500)
    assert set(np.unique(x)) <= {0.0, 1.0, 2.0, 3.0}
    assert len(np.unique(x[:, 0])) == 4  # random members, not always the same


def test_improvise_hmcr_zero_is_uniform_in_bounds():
    rng = np.random.default_rng(2)
    memory = HarmonyMemory(2, 2)
    memory.consider(np.zeros(2), 0.0)
    low, high = np.array([1.0, -2.0]), np.array([2.0, -1.0])
    x = memory.improvise(rng, low, high, hmcr=0.0, par=1.0, bw=5.0, n=2000)
    assert np.all(x >= low) and np.all(x <= high)
    np.testing.assert_allclose(x.mean(axis=0), (low + high) / 2, atol=0.03)


def test_pitch_adjustment_stays_within_bw_and_bounds():
    rng = np.random.default_rng(3)
    memory = HarmonyMemory(1, 2)
    memory.consider(np.array([0.0, 0.0]), 0.0)
    x = memory.improvise(rng, np.full(2, -0.05), np.full(2, 1.0), hmcr=1.0, par=1.0, bw=0.1,
                         n=1000)
    assert np.all(np.abs(x) <= 0.1 + 1e-12) and np.all(x >= -0.05)
    assert np.any(x != 0.0)


def test_consider_many_equals_consider_in_turn():
    rng = np.random.default_rng(4)
    xs, fs = rng.normal(size=(40, 3)), rng.uniform(size=40)
    fs[[3, 17]] = np.inf  # never stored
    one, many = HarmonyMemory(6, 3), HarmonyMemory(6, 3)
    stored_one = [one.consider(x, f) for x, f in zip(xs, fs, strict=True)]
    stored_many = many.consider_many(xs, fs)
    assert stored_many.tolist() == stored_one
    np.testing.assert_array_equal(many.harmonies, one.harmonies)  # same rows, same order
    np.testing.assert_array_equal(many.fitness, one.fitness)
