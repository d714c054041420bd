import numpy as np
import pytest

from trajectory.errors import InvalidLimitsError
from trajectory.limits import Limits


@pytest.mark.parametrize(
    "bad", [np.array([1.0, 0.0]), np.array([1.0, -2.0]), np.array([1.0, np.nan]),
            np.array([1.0, np.inf])])
def test_non_positive_or_non_finite_limits_raise(bad):
    with pytest.raises(InvalidLimitsError, match="finite and strictly positive"):
        Limits(bad, [1.0, 1.0])
    with pytest.raises(InvalidLimitsError, match="max_acceleration"):
        Limits([1.0, 1.0], bad)
    with pytest.raises(InvalidLimitsError, match="max_jerk"):
        Limits([1.0, 1.0], [1.0, 1.0], max_jerk=bad)


def test_shapes_must_agree_and_scalars_broadcast():
    with pytest.raises(InvalidLimitsError, match=r"shape \(2,\)"):
        Limits([1.0, 1.0], [1.0, 1.0, 1.0])
    lim = Limits([1.0, 2.0], 3.0, max_jerk=4.0)
    np.testing.assert_array_equal(lim.max_acceleration, [3.0, 3.0])
    np.testing.assert_array_equal(lim.scaled(0.5).max_jerk, [2.0, 2.0])
