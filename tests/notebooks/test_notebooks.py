"""Every notebook runs top to bottom with small settings (REDARM_NOTEBOOK_QUICK=1)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fixtures.optional import requires

nbformat = pytest.importorskip("nbformat", reason="needs nbformat (pip install -e '.[notebooks]')")
nbclient = pytest.importorskip("nbclient", reason="needs nbclient (pip install -e '.[notebooks]')")

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
# what each notebook imports beyond the base install
NEEDS = {"02_planning_and_trajectory": ("ompl",), "03_benchmark": ("ompl",),
         "04_rl_baseline": ("stable_baselines3",)}


def test_there_are_notebooks_and_they_are_stripped() -> None:
    assert len(NOTEBOOKS) >= 4
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            assert not cell.get("outputs"), f"{path.name} is committed with outputs"


@pytest.mark.slow
@pytest.mark.parametrize("path", [pytest.param(p, marks=requires(*NEEDS.get(p.stem, ())))
                                  for p in NOTEBOOKS], ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("REDARM_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
