import csv

import numpy as np

from trajectory import Limits, export_csv, export_npz, plot_trajectory, time_parameterize


def _traj(arm):
    w = arm.q_home + np.array([[0.0] * 6, [0.1] * 6, [0.2, 0.0, 0.1, 0.2, 0.1, 0.3]])
    return time_parameterize(w, arm.max_velocity, arm.max_acceleration, arm.max_jerk)


def test_plot_writes_one_png_figure(arm, tmp_path):
    traj = _traj(arm)
    out = tmp_path / "traj.png"
    fig = plot_trajectory(traj, Limits(arm.max_velocity, arm.max_acceleration, arm.max_jerk),
                          path=out)
    assert out.stat().st_size > 10_000
    assert len(fig.axes) == 4 * 6


def test_plot_leaves_the_backend_and_pyplot_alone(arm):
    import matplotlib
    from matplotlib import _pylab_helpers
    from matplotlib.figure import Figure

    before = matplotlib.get_backend()
    matplotlib.use("pdf")  # a caller's non-Agg backend (a notebook's inline one, say)
    try:
        n_figures = _pylab_helpers.Gcf.get_num_fig_managers()
        fig = plot_trajectory(_traj(arm))
        assert isinstance(fig, Figure)
        assert matplotlib.get_backend() == "pdf"
        assert _pylab_helpers.Gcf.get_num_fig_managers() == n_figures  # nothing left open
    finally:
        matplotlib.use(before)


def test_npz_and_csv_round_trip(arm, tmp_path):
    traj = _traj(arm)
    data = np.load(export_npz(traj, tmp_path / "t.npz", rate=100.0))
    s = traj.sample(data["t"])
    np.testing.assert_array_equal(data["q"], s.positions)
    np.testing.assert_array_equal(data["qddd"], s.jerks)
    np.testing.assert_array_equal(data["waypoints"], traj.waypoints)
    path = export_csv(traj, tmp_path / "t.csv", rate=100.0)
    with open(path) as f:
        header = next(csv.reader(f))
    assert header[:3] == ["t", "q0", "q1"] and len(header) == 1 + 4 * 6
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1:7], s.positions, rtol=1e-11, atol=1e-11)
