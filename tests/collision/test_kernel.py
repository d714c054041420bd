"""The kernels' numba cache: keyed by the sources they compile in, never stale."""

from pathlib import Path

import numba
import pytest

from redarm_gym.collision import flat, kernel
from redarm_gym.robot import dh_step, kernel_cache, trig, vec3
from redarm_gym.robot.numba_cache import cache_dir


@pytest.fixture
def sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    for name in ("a.py", "b.py"):
        (tmp_path / name).write_text(f"# {name}\n")
    return tmp_path


def test_cache_dir_follows_every_source_and_prunes_stale_ones(sources: Path) -> None:
    first = cache_dir(sources, ("a.py", "b.py"))
    assert first is not None and Path(first).is_dir()
    assert Path(first).parent == sources / "__pycache__"
    assert cache_dir(sources, ("a.py", "b.py")) == first  # same sources, same place
    (sources / "b.py").write_text("# b.py, edited\n")  # a dependency changes
    second = cache_dir(sources, ("a.py", "b.py"))
    assert second is not None and second != first
    assert Path(second).is_dir() and not Path(first).exists()
    assert sorted(p.name for p in (sources / "__pycache__").iterdir()) == [Path(second).name]


def test_cache_dir_honours_numba_cache_dir(sources: Path, tmp_path_factory,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    user = tmp_path_factory.mktemp("numba_cache")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(user))
    assert Path(cache_dir(sources, ("a.py", "b.py"))).parent == user


def test_missing_source_disables_the_cache(sources: Path) -> None:
    assert cache_dir(sources, ("a.py", "missing.py")) is None


def test_kernels_are_cached_in_the_keyed_directory() -> None:
    assert kernel._CACHE_DIR is not None
    for name in ("place_capsules", "place_capsules_batch", "query_kernel", "edge_kernel",
                 "edges_kernel", "edge_one", "scratch", "query_core"):
        assert getattr(kernel, name)._cache.cache_path.startswith(kernel._CACHE_DIR)
    assert flat.query_flat._cache.cache_path.startswith(kernel._CACHE_DIR)
    assert numba.config.CACHE_DIR != kernel._CACHE_DIR  # restored after decorating


def test_cache_dir_covers_the_robot_kinematics() -> None:
    """The capsule placement compiles in the robot's DH step: its sources key the cache."""
    here = Path(kernel.__file__).parent
    covered = {(here / name).resolve() for name in kernel._CACHED_SOURCES}
    assert {Path(m.__file__).resolve() for m in (dh_step, trig, vec3)} <= covered


def test_robot_cache_covers_every_robot_kernel_module() -> None:
    """Every robot module with kernels cached by ``kernel_cache`` is among its sources, and so is
    everything those kernels inline (``vec3``, ``trig``, ``dh_step``)."""
    here = Path(kernel_cache.__file__).parent
    users = {p.name for p in here.glob("*.py")
             if "from redarm_gym.robot.kernel_cache import njit" in p.read_text()}
    assert {"kinematics.py", "dynamics.py", "dh_rows.py", "trig.py", "vec3.py"} <= users
    assert users <= set(kernel_cache.SOURCES)
    assert all((here / name).is_file() for name in kernel_cache.SOURCES)
