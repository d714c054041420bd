"""The README's Python snippets run, in order, as a newcomer would paste them."""

from __future__ import annotations

import re
from pathlib import Path

from fixtures.optional import requires

README = Path(__file__).resolve().parents[1] / "README.md"


@requires("stable_baselines3", "ompl")
def test_readme_snippets_run() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 4
    namespace: dict = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), namespace)  # the README's own code
    assert namespace["result"].success
    assert namespace["report"].max_ratio() <= 1.0 + 1e-6
    namespace["env"].close()


def test_readme_names_the_two_commands_and_ci_runs_the_test_one() -> None:
    text = README.read_text()
    assert "\n    make demo\n" in text and "\n    make test\n" in text
    ci = (README.parent / ".ci" / "run").read_text()
    assert "make test" in ci
