"""The sidecar written next to every saved model: what was trained, on which env, with what.

``<model>.zip`` is accompanied by ``<model>.json``: algorithm, HER flag, env id, the env's full
keyword arguments, the observation/action spaces, timesteps, seed, the exact command line and
the package versions. Loading a model checks the env it is used on against this record and
raises :class:`EnvMismatchError` when they differ.
"""

from __future__ import annotations

import inspect
import json
import platform
import subprocess
import sys
import warnings
from dataclasses import asdict, dataclass, field
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import gymnasium as gym

from planners.rl.errors import EnvMismatchError, ModelFileError

FORMAT = "redarm-sb3/1"
# Env kwargs that change only the reward (not dynamics, observations or episode ends): a model
# may be evaluated with other values (success, collision, length are unaffected; the return
# is reported with the evaluation env's reward). A difference is warned about, not refused.
REWARD_ONLY_KWARGS = frozenset({"reward_type", "collision_penalty"})
_PACKAGES = ("redarm-gym", "stable-baselines3", "torch", "gymnasium", "numpy", "pybullet", "numba")


def package_versions() -> dict[str, str]:
    """Versions of Python and the packages that shape a training run."""
    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_commit(cwd: Path | None = None) -> str:
    """The HEAD commit of the source tree (``"unknown"`` outside a git checkout)."""
    try:
        root = cwd or Path(__file__).resolve().parent
        res = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=5
        )
        return res.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def command_line() -> str:
    """The command line of this process, as typed (program name + arguments)."""
    return " ".join([Path(sys.argv[0]).name, *sys.argv[1:]])


def jsonable(value: Any) -> Any:
    """``value`` round-tripped through JSON (non-JSON leaves become their ``repr``)."""
    return json.loads(json.dumps(value, default=repr, sort_keys=True))


def env_defaults(env: gym.Env) -> dict[str, Any]:
    """The keyword defaults of the env's constructor."""
    return {
        name: p.default
        for name, p in inspect.signature(type(env.unwrapped).__init__).parameters.items()
        if p.default is not inspect.Parameter.empty
    }


def env_settings(env: gym.Env) -> tuple[str, dict[str, Any], int | None]:
    """(env id, keyword arguments, max_episode_steps) of a ``gym.make`` env.

    The keyword arguments are the constructor's defaults overridden by the registered and the
    ``gym.make`` ones, so an explicit default and an omitted one compare equal.
    """
    spec = env.spec
    defaults = env_defaults(env)
    given = {} if spec is None else dict(spec.kwargs)
    kwargs = {k: v for k, v in {**defaults, **given}.items() if k != "render_mode"}
    env_id = type(env.unwrapped).__name__ if spec is None else spec.id
    return env_id, jsonable(kwargs), None if spec is None else spec.max_episode_steps


@dataclass
class ModelMetadata:
    """What a saved model is: enough to check compatibility and to reproduce the run."""

    algo: str
    her: bool
    env_id: str
    env_kwargs: dict[str, Any]
    max_episode_steps: int | None
    observation_space: str
    action_space: str
    num_timesteps: int
    seed: int
    command_line: str
    versions: dict[str, str] = field(default_factory=package_versions)
    git_commit: str = field(default_factory=git_commit)
    format: str = FORMAT
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_env(cls, env: gym.Env, **fields: Any) -> ModelMetadata:
        """Metadata whose env fields are read from ``env`` (a ``gym.make`` env)."""
        env_id, kwargs, max_steps = env_settings(env)
        return cls(
            env_id=env_id,
            env_kwargs=kwargs,
            max_episode_steps=max_steps,
            observation_space=repr(env.observation_space),
            action_space=repr(env.action_space),
            **fields,
        )

    def save(self, model_path: Path) -> Path:
        """Write the sidecar of ``model_path`` (``x.zip`` -> ``x.json``); returns its path."""
        path = sidecar_path(model_path)
        path.write_text(json.dumps(jsonable(asdict(self)), indent=2, sort_keys=True) + "\n")
        return path

    @classmethod
    def load(cls, model_path: Path) -> ModelMetadata:
        """Read the sidecar of ``model_path``; raises :class:`ModelFileError` if it is missing."""
        path = sidecar_path(model_path)
        if not path.is_file():
            raise ModelFileError(
                f"no metadata {path} next to model {model_path}: models must be saved by "
                "`redarm train` (the sidecar records the env settings they were trained with)"
            )
        data = json.loads(path.read_text())
        if data.get("format") != FORMAT:
            raise ModelFileError(f"{path}: format {data.get('format')!r}, expected {FORMAT!r}")
        return cls(**data)

    def check_env(self, env: gym.Env) -> None:
        """Raise :class:`EnvMismatchError` unless ``env`` has the settings trained with.

        Differences in :data:`REWARD_ONLY_KWARGS` only warn (see there).
        """
        env_id, kwargs, max_steps = env_settings(env)
        # a keyword the env gained after training: the model saw its default behaviour
        added = jsonable({k: v for k, v in env_defaults(env).items()
                          if k not in self.env_kwargs and k != "render_mode"})
        problems, reward_only = [], []
        if env_id != self.env_id:
            problems.append(f"env id {env_id!r} (trained on {self.env_id!r})")
        for key in sorted(set(kwargs) | set(self.env_kwargs)):
            now = kwargs.get(key, "<unset>")
            then = self.env_kwargs.get(key, added.get(key, "<unset>"))
            if now != then:
                text = f"env kwarg {key}={now!r} (trained with {then!r})"
                (reward_only if key in REWARD_ONLY_KWARGS else problems).append(text)
        if max_steps != self.max_episode_steps:
            problems.append(
                f"max_episode_steps={max_steps} (trained with {self.max_episode_steps})"
            )
        for name, space in (("observation", env.observation_space), ("action", env.action_space)):
            saved = getattr(self, f"{name}_space")
            if repr(space) != saved:
                problems.append(f"{name} space {space!r} (trained with {saved})")
        if problems:
            raise EnvMismatchError(
                "model was trained with other env settings: " + "; ".join(problems)
                + ". Evaluate it with the env settings it was trained with "
                "(pass them with --env-kwargs) or retrain."
            )
        if reward_only:
            warnings.warn(
                "model trained with another reward (episodes and metrics are unaffected, the "
                "return uses the evaluation env's reward): " + "; ".join(reward_only),
                stacklevel=2,
            )


def sidecar_path(model_path: Path) -> Path:
    """``run/model.zip`` -> ``run/model.json`` (also for a path given without ``.zip``)."""
    p = Path(model_path)
    return p.with_suffix(".json") if p.suffix == ".zip" else p.with_name(p.name + ".json")
