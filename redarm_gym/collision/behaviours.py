"""Obstacle behaviours whose future cannot be read off their present: random walks, stop-and-go,
walkers that head for a point. Each is a ``MotionModel`` sampled whole at construction.

A behaviour is a ``Controller`` that picks a commanded acceleration every ``step`` [s]; the
simulator ``simulate`` turns the commands into a piecewise-constant-acceleration motion that
keeps three documented bounds at every instant from ``t0`` (<= 0) on, rounding included:

- speed |v(t)| <= ``max_speed`` [m/s]: a command that would end a step faster is projected onto
  the speed ball (|v| is convex in t on a segment, so its maximum is at a knot);
- acceleration |a(t)| <= ``max_acceleration`` [m/s^2] (commands are clipped; braking uses at most
  that much);
- the centre stays inside the box [low, high] [m]: a step is taken only if the Bezier control
  points of its parabola (p0, p0 + v0 h / 2, p1) lie in the box (a parabola lies in their
  convex hull) and the obstacle can still stop inside the box afterwards, by braking along its
  velocity; otherwise it brakes. Walls are met by smooth braking, never by a
  bounce, so the acceleration bound holds everywhere.

``PiecewiseAcceleration`` is the resulting model: knots every ``step`` from ``t0`` <= 0, the
centre's position, velocity and acceleration per segment, evaluated in closed form. Before
``t0`` (before any episode starts) the centre rests where it is at ``t0``; at the end of the
sampled horizon it brakes to rest and stays there. The randomness is drawn from the generator
given at construction only: the same generator state gives the same motion, and nothing about
the future is visible in the present state beyond the bounds above.

``through(point, velocity, t_pass, ...)`` samples a behaviour that is at ``point`` with
``velocity`` at time ``t_pass``: it simulates forward from there to the horizon and, with the
velocity reversed, backward to t = 0 (the bounds are symmetric under time reversal: positions
and accelerations are kept, velocities change sign).

Behaviours (controllers):

- ``RandomWalk``: an acceleration drawn uniformly in direction and in [0.3, 1] x
  ``max_acceleration`` in magnitude, held for exponentially distributed times (mean
  ``mean_hold`` [s]) and redrawn.
- ``StopAndGo``: along a line through a point, cruising at ``speed`` for random times
  (``go_range`` [s]), braking to a pause of random length (``pause_range`` [s]), then going on,
  reversing with probability ``reverse_probability``; it turns back ``half_length`` [m] from
  the point. Without pauses (``pause_range=None``) it is a patrol with smooth turns.
- ``Walker``: holds its velocity for ``straight_time`` [s] (it walks straight through the point
  it heads for), then wanders as a ``RandomWalk``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from redarm_gym.collision.errors import GeometryError
from redarm_gym.collision.obstacles import MotionModel
from redarm_gym.collision.primitives import vec3

_TOL = 1e-9  # [m] rounding allowance of the knot consistency check
# Limits are applied at (1 - 1e-12) of the bound, so rounding never lifts a speed or an
# acceleration above it: max_speed and max_acceleration of a model are <= the bounds exactly.
_SHRINK = 1.0 - 1e-12


def _finite_positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise GeometryError(f"{name} must be a positive finite number, got {value!r}")
    return v


@dataclass(frozen=True)
class MotionBounds:
    """What every sampled motion keeps: ``max_speed`` [m/s], ``max_acceleration`` [m/s^2], the
    centre inside [``low``, ``high``] [m]; commands are applied every ``step`` [s]."""

    max_speed: float
    max_acceleration: float
    low: np.ndarray
    high: np.ndarray
    step: float = 0.1

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_speed", _finite_positive(self.max_speed, "max_speed"))
        object.__setattr__(self, "max_acceleration",
                           _finite_positive(self.max_acceleration, "max_acceleration"))
        object.__setattr__(self, "step", _finite_positive(self.step, "step"))
        low, high = vec3(self.low, "low"), vec3(self.high, "high")
        if np.any(high <= low):
            raise GeometryError(f"low must be < high on every axis, got {low} and {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def grown_to(self, point: np.ndarray, margin: float) -> MotionBounds:
        """These bounds with the box grown to hold ``point`` (3,) [m] ``margin`` [m] inside."""
        return MotionBounds(self.max_speed, self.max_acceleration,
                            np.minimum(self.low, point - margin),
                            np.maximum(self.high, point + margin), self.step)

    def braking_distance(self, speed: float) -> float:
        """Distance [m] to rest from ``speed`` [m/s] when braking decelerates by
        ``max_acceleration`` per step, and in the last step by exactly what is left."""
        a, h = self.max_acceleration, self.step
        n = math.floor(speed / (a * h))
        rest = speed - n * a * h
        return n * speed * h - 0.5 * a * h * h * n * n + 0.5 * rest * h


class Controller(ABC):
    """A controller: the commanded acceleration [m/s^2] at step ``k`` from state (p, v).

    ``direction`` is +1 when simulating forward in time, -1 backward (time-reversed)."""

    @abstractmethod
    def command(self, k: int, p: Vec, v: Vec) -> Vec:
        """The acceleration [m/s^2] wanted over step ``k`` (may exceed the bounds)."""


def _random_direction(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


Vec = tuple[float, float, float]
_ZERO: Vec = (0.0, 0.0, 0.0)


class RandomWalk(Controller):
    """Acceleration redrawn at exponentially distributed times (mean ``mean_hold`` [s])."""

    def __init__(self, rng: np.random.Generator, bounds: MotionBounds, mean_hold: float = 1.5,
                 start_step: int = 0) -> None:
        self.rng, self.bounds = rng, bounds
        self.mean_hold = _finite_positive(mean_hold, "mean_hold")
        self._next = start_step
        self._a = _ZERO

    def command(self, k: int, p: Vec, v: Vec) -> Vec:
        if k >= self._next:
            a_max = self.bounds.max_acceleration
            a = _random_direction(self.rng) * a_max * self.rng.uniform(0.3, 1.0)
            self._a = tuple(a.tolist())
            hold = self.rng.exponential(self.mean_hold)
            self._next = k + max(1, round(hold / self.bounds.step))
        return self._a


def _towards(v_target: Vec, v: Vec, step: float) -> Vec:
    """The acceleration that reaches ``v_target`` within one ``step`` (``simulate`` clips it)."""
    return ((v_target[0] - v[0]) / step, (v_target[1] - v[1]) / step,
            (v_target[2] - v[2]) / step)


class StopAndGo(Controller):
    """Cruise along ``axis`` (unit) at ``speed`` [m/s], pause, go on or reverse (see module)."""

    def __init__(self, rng: np.random.Generator, bounds: MotionBounds, anchor: np.ndarray,
                 axis: np.ndarray, speed: float, sign: float, half_length: float,
                 go_range: tuple[float, float] = (1.0, 4.0),
                 pause_range: tuple[float, float] | None = (0.5, 2.5),
                 reverse_probability: float = 0.4) -> None:
        self.rng, self.bounds = rng, bounds
        self.anchor = tuple(np.asarray(anchor, float).tolist())
        self.axis = tuple(np.asarray(axis, float).tolist())
        self.speed, self.sign, self.half_length = float(speed), float(sign), float(half_length)
        self.go_range, self.pause_range = go_range, pause_range
        self.reverse_probability = float(reverse_probability)
        self._going = True
        self._until = self._draw(go_range)

    def _draw(self, span: tuple[float, float]) -> int:
        return max(1, round(self.rng.uniform(*span) / self.bounds.step))

    def command(self, k: int, p: Vec, v: Vec) -> Vec:
        if self.pause_range is not None and k >= self._until:
            if self._going:
                self._until = k + self._draw(self.pause_range)
            else:
                if self.rng.random() < self.reverse_probability:
                    self.sign = -self.sign
                self._until = k + self._draw(self.go_range)
            self._going = not self._going
        along = sum((pi - ci) * ui for pi, ci, ui in zip(p, self.anchor, self.axis, strict=True))
        if self.sign * along > self.half_length:
            self.sign = -self.sign  # the end of its line: turn back (braking smoothly)
        target = _axpy(self.sign * self.speed, self.axis, _ZERO) if self._going else _ZERO
        return _towards(target, v, self.bounds.step)


class Walker(Controller):
    """Straight at constant velocity for ``straight_time`` [s], then a ``RandomWalk``."""

    def __init__(self, rng: np.random.Generator, bounds: MotionBounds, straight_time: float,
                 mean_hold: float = 1.5) -> None:
        self._straight_steps = max(0, round(straight_time / bounds.step))
        self._walk = RandomWalk(rng, bounds, mean_hold, start_step=self._straight_steps)

    def command(self, k: int, p: Vec, v: Vec) -> Vec:
        if k < self._straight_steps:
            return _ZERO
        return self._walk.command(k, p, v)


def _norm(x: Vec) -> float:
    return math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])


def _axpy(alpha: float, x: Vec, y: Vec) -> Vec:
    """alpha x + y."""
    return (alpha * x[0] + y[0], alpha * x[1] + y[1], alpha * x[2] + y[2])


class _Box:
    """The bounds in plain floats: the simulator's inner loop runs on 3-tuples (numpy's
    per-call overhead dominates arrays of three)."""

    def __init__(self, bounds: MotionBounds) -> None:
        self.bounds = bounds
        self.low, self.high = tuple(bounds.low.tolist()), tuple(bounds.high.tolist())
        self.h, self.a_max, self.v_max = bounds.step, bounds.max_acceleration, bounds.max_speed
        self.centre = tuple(0.5 * (lo + hi) for lo, hi in zip(self.low, self.high, strict=True))

    def inside(self, p: Vec) -> bool:
        lo, hi = self.low, self.high
        return (lo[0] <= p[0] <= hi[0]) and (lo[1] <= p[1] <= hi[1]) and (lo[2] <= p[2] <= hi[2])

    def stoppable(self, p: Vec, v: Vec) -> bool:
        speed = _norm(v)
        if speed == 0.0:
            return self.inside(p)
        return self.inside(p) and self.inside(
            _axpy(self.bounds.braking_distance(speed) / speed, v, p))

    def brake(self, v: Vec) -> Vec:
        speed = _norm(v)
        if speed == 0.0:
            return (0.0, 0.0, 0.0)
        return _axpy(-min(_SHRINK * self.a_max, speed / self.h) / speed, v, (0.0, 0.0, 0.0))

    def step_ok(self, p: Vec, v: Vec, a: Vec) -> bool:
        h = self.h
        p1 = _axpy(0.5 * h * h, a, _axpy(h, v, p))
        return (self.inside(_axpy(0.5 * h, v, p)) and self.inside(p1)
                and self.stoppable(p1, _axpy(h, a, v)))


def simulate(behaviour: Controller, bounds: MotionBounds, p0: np.ndarray, v0: np.ndarray,
             n_steps: int, come_to_rest: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knot positions (K + 1, 3) [m], velocities (K + 1, 3) [m/s] and segment accelerations
    (K, 3) [m/s^2] of ``n_steps`` commanded steps from (p0, v0), then (``come_to_rest``)
    braking steps until at rest. Raises ``GeometryError`` if (p0, v0) breaks the bounds."""
    box = _Box(bounds)
    h, a_max, v_max = box.h, box.a_max, box.v_max
    p: Vec = tuple(np.asarray(p0, dtype=float).tolist())
    v: Vec = tuple(np.asarray(v0, dtype=float).tolist())
    if _norm(v) > v_max * (1 + 1e-12) or not box.stoppable(p, v):
        raise GeometryError(f"the start state p={p}, v={v} breaks the bounds {bounds}")
    ps, vs, accs = [p], [v], []
    zero = _ZERO
    k = 0
    while k < n_steps or (come_to_rest and v != zero):
        if k < n_steps:
            a = behaviour.command(k, p, v)
            norm = _norm(a)
            if norm > _SHRINK * a_max:
                a = _axpy(_SHRINK * a_max / norm - 1.0, a, a)
            v1 = _axpy(h, a, v)
            speed = _norm(v1)
            if speed > _SHRINK * v_max:  # project onto the speed ball (never lengthens a)
                a = _axpy(-1.0 / h, v, _axpy(_SHRINK * v_max / (speed * h), v1, zero))
            if not box.step_ok(p, v, a):
                a = box.brake(v)
                if v == zero:  # at rest against a wall: ease towards the box centre
                    toward = _axpy(-1.0, p, box.centre)
                    gain = 0.5 * min(a_max, v_max / h) / max(_norm(toward), 1e-12)
                    a = _axpy(gain, toward, zero)
                    if not box.step_ok(p, v, a):
                        a = zero
        else:
            a = box.brake(v)
        p = _axpy(0.5 * h * h, a, _axpy(h, v, p))
        v = _axpy(h, a, v)
        if _norm(v) <= 1e-12 * v_max:
            v = zero
        ps.append(p)
        vs.append(v)
        accs.append(a)
        k += 1
    return np.array(ps), np.array(vs), np.array(accs).reshape(-1, 3)


@dataclass(frozen=True, eq=False)
class PiecewiseAcceleration(MotionModel):
    """Constant acceleration on each segment [t0 + k step, t0 + (k + 1) step] (see module).

    ``positions`` (K + 1, 3) [m] and ``velocities`` (K + 1, 3) [m/s] at the knots,
    ``accelerations`` (K, 3) [m/s^2] per segment; consecutive knots must agree with the
    constant-acceleration formula. ``t0`` <= 0 [s]; the last velocity must be zero (at rest).
    """

    t0: float
    step: float
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    _speed_bound: float = field(init=False, repr=False)
    _accel_bound: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        step = _finite_positive(self.step, "step")
        t0 = float(self.t0)
        if not (math.isfinite(t0) and t0 <= 0.0):
            raise GeometryError(f"t0 must be a finite time <= 0 s, got {self.t0!r}")
        arrays = []
        for name in ("positions", "velocities", "accelerations"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
                raise GeometryError(f"{name} must be a finite (n, 3) array, got {arr.shape}")
            arr.setflags(write=False)
            arrays.append(arr)
            object.__setattr__(self, name, arr)
        p, v, a = arrays
        if len(a) < 1 or p.shape != v.shape or len(p) != len(a) + 1:
            raise GeometryError(f"need K >= 1 segments with K + 1 knots, got {len(p)} positions, "
                                f"{len(v)} velocities, {len(a)} accelerations")
        ends = p[:-1] + v[:-1] * step + 0.5 * a * step * step
        scale = 1.0 + float(np.max(np.abs(p)))
        if np.max(np.abs(ends - p[1:])) > _TOL * scale or \
                np.max(np.abs(v[:-1] + a * step - v[1:])) > _TOL * scale:
            raise GeometryError("consecutive knots disagree with constant acceleration")
        if np.any(v[-1] != 0.0):
            raise GeometryError(f"the motion must end at rest, got velocity {v[-1]}")
        object.__setattr__(self, "t0", t0)
        object.__setattr__(self, "step", step)
        object.__setattr__(self, "_speed_bound", float(np.max(np.linalg.norm(v, axis=1))))
        object.__setattr__(self, "_accel_bound", float(np.max(np.linalg.norm(a, axis=1))))

    @property
    def t_end(self) -> float:
        """Time [s] from which the centre rests at its last knot."""
        return self.t0 + len(self.accelerations) * self.step

    def _segment(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tc = np.clip(t, self.t0, self.t_end)
        k = np.clip(np.floor((tc - self.t0) / self.step).astype(np.int64), 0,
                    len(self.accelerations) - 1)
        return tc, k, tc - (self.t0 + k * self.step)

    def center_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """p_k + v_k dt + a_k dt^2 / 2 on the segment k holding t: (..., 3) [m]."""
        _, k, dt = self._segment(t)
        dt = dt[..., None]
        return self.positions[k] + self.velocities[k] * dt + 0.5 * self.accelerations[k] * dt**2

    def center_velocity_at(self, t: np.ndarray, start: np.ndarray) -> np.ndarray:
        """v_k + a_k dt inside [t0, t_end], zero outside: (..., 3) [m/s]."""
        tc, k, dt = self._segment(t)
        vel = self.velocities[k] + self.accelerations[k] * dt[..., None]
        return np.where((tc == t)[..., None], vel, 0.0)

    @property
    def max_speed(self) -> float:
        """The largest knot speed [m/s], the exact maximum of |v(t)| (convex per segment)."""
        return self._speed_bound

    @property
    def max_acceleration(self) -> float:
        """The largest segment acceleration [m/s^2], the exact maximum of |a(t)|."""
        return self._accel_bound

    def check_start(self, start: np.ndarray) -> None:
        at0 = self.center_at(np.asarray(0.0), start)
        if not np.allclose(start, at0, atol=1e-9):
            raise GeometryError(f"the shape must start where the motion is at t = 0, {at0}, "
                                f"got {start}")


def through(point: np.ndarray, velocity: np.ndarray, t_pass: float, horizon: float,
            bounds: MotionBounds, make_behaviour: Callable[[int], Controller]
            ) -> PiecewiseAcceleration:
    """The motion at ``point`` (3,) [m] with ``velocity`` (3,) [m/s] at ``t_pass`` [s] in
    [0, horizon], sampled over [0, ``horizon``] [s] then braked to rest.

    ``make_behaviour(direction)`` returns the controller for the forward (+1) or the
    time-reversed (-1) part; it owns the randomness (draw both from one seeded generator).
    """
    if not 0.0 <= t_pass <= horizon:
        raise GeometryError(f"t_pass must lie in [0, horizon = {horizon}] s, got {t_pass!r}")
    h = bounds.step
    n_back = math.ceil(t_pass / h)
    if t_pass - n_back * h > 0.0:  # rounding: the samples must start at t0 <= 0
        n_back += 1
    n_fwd = max(1, math.ceil((horizon - t_pass) / h - 1e-9))
    point, velocity = vec3(point, "point"), vec3(velocity, "velocity")
    pf, vf, af = simulate(make_behaviour(1), bounds, point, velocity, n_fwd, come_to_rest=True)
    pb, vb, ab = simulate(make_behaviour(-1), bounds, point, -velocity, n_back,
                          come_to_rest=False)
    return PiecewiseAcceleration(
        t0=t_pass - n_back * h, step=h,
        positions=np.concatenate([pb[::-1], pf[1:]]),
        velocities=np.concatenate([-vb[::-1], vf[1:]]),
        accelerations=np.concatenate([ab[::-1], af]))
