"""Model files are pickles: their SHA-256 is recorded beside them and checked on load."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3", reason="needs the rl extra (stable-baselines3)")

from planners.rl.digest import check_digest, digest_path, record_digest, sha256_of
from planners.rl.errors import ModelFileError
from planners.rl.policy import load_model
from planners.rl.shipped import SHIPPED_MODEL


def test_the_shipped_model_matches_its_recorded_digest() -> None:
    assert digest_path(SHIPPED_MODEL).is_file()
    assert check_digest(SHIPPED_MODEL) is True


def test_a_tampered_model_is_refused_before_unpickling(tmp_path: Path) -> None:
    model = tmp_path / SHIPPED_MODEL.name
    shutil.copy(SHIPPED_MODEL, model)
    shutil.copy(SHIPPED_MODEL.with_suffix(".json"), tmp_path / model.with_suffix(".json").name)
    shutil.copy(digest_path(SHIPPED_MODEL), digest_path(model))
    with model.open("ab") as f:
        f.write(b"\0")
    with pytest.raises(ModelFileError, match="does not match its recorded SHA-256"):
        load_model(model)


def test_record_then_check(tmp_path: Path) -> None:
    f = tmp_path / "m.zip"
    f.write_bytes(b"abc")
    assert check_digest(f) is False  # nothing recorded
    record_digest(f)
    assert digest_path(f).read_text().split() == [sha256_of(f), "m.zip"]
    assert sha256_of(f) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    assert check_digest(f) is True
