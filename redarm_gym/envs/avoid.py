"""``AvoidEnv``: the boom manipulator reaching a target among moving obstacles (``Avoid-v0``)."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping, Sequence
from enum import Enum
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from redarm_gym.collision import CollisionChecker
from redarm_gym.collision.obstacles import MovingObstacle
from redarm_gym.envs import observation as obs_layout
from redarm_gym.envs.errors import EnvConfigError, InvalidActionError
from redarm_gym.envs.scenarios import Scenario, ScenarioConfig, generate, parse_choice
from redarm_gym.envs.servo import command_velocity, servo_substep
from redarm_gym.envs.tier_scenarios import place_obstacles, scenario_config
from redarm_gym.envs.tiers import TIERS, Tier
from redarm_gym.envs.world import Contact, World
from redarm_gym.robot import RedArm

CLEARANCE_QUERY = 5.0  # [m] ``min_clearance`` is capped at this distance
# Longest physics substep [s]: no point of the arm moves faster than ``MAX_POINT_SPEED`` [m/s]
# (``robot.motion_bound``) and an obstacle at a few m/s, so in one substep nothing moves by
# more than (MAX_POINT_SPEED + obstacle speed) * MAX_SUBSTEP [m], less than the 0.72 m needed to
# pass through the thinnest arm capsule (r = 0.16 m) plus the thinnest default obstacle (0.2 m)
# undetected (tests/envs check the inequality).
MAX_SUBSTEP = 0.05
_TRACK_CHUNK_STEPS = 20  # obstacle motion is tabulated this many control steps at a time


class RewardType(str, Enum):
    """``"dense"``: minus the tool-target distance [m]; ``"sparse"``: -1 until success."""

    DENSE = "dense"
    SPARSE = "sparse"


class ControlMode(str, Enum):
    """How an action in [-1, 1]^6 is read (see ``servo.command_velocity``)."""

    POSITION_INCREMENT = "position_increment"
    VELOCITY = "velocity"


def _positive(value: object, name: str, integer: bool = False) -> float:
    ok_type = isinstance(value, int | np.integer) if integer else isinstance(
        value, int | float | np.integer | np.floating)
    if isinstance(value, bool) or not ok_type or not math.isfinite(value) or value <= 0:
        kind = "a positive integer" if integer else "a positive finite number"
        raise EnvConfigError(f"{name} must be {kind}, got {value!r}")
    return value  # type: ignore[return-value]


class AvoidEnv(gym.Env):
    """The six-joint boom manipulator of the seed paper reaching a target among moving obstacles.

    ## Description
    A fixed-base redundant boom arm (4 revolute + 2 prismatic joints, Table 1 of the paper,
    reach ~10 m) must bring its tool to a target position while obstacles (spheres and boxes)
    move through its workspace. PyBullet (DIRECT client per env) is the ground truth for
    contacts; the joints are driven kinematically by a velocity- and acceleration-limited servo
    that brakes for the joint limits (``redarm_gym.envs.servo``; within these limits the
    inverse dynamics stays below the spec's efforts, at most 47 % along bang-bang motions, so
    effort limits hold too), the obstacles by their motion models (``collision.obstacles``).
    Kinematic driving was chosen over PyBullet's motors: links of 150 kg to 3 t need small
    steps and tuned gains to track stably, and dynamics at 240 Hz run ~3x slower.

    The v1 ids are tiers (``env.unwrapped.tier``, a ``redarm_gym.envs.tiers.Tier``; the
    module lists them): ``Avoid-v1`` (the standard scene), ``AvoidSurprise-v1`` (random walks,
    stop-and-go, walkers), ``AvoidCrowded-v1`` (8-12 faster obstacles),
    ``AvoidAdversarial-v1`` (start and goal not kept clear, walkers through the start
    posture), ``Reach-v1``. Their obstacles' futures are drawn at reset from the env's seed
    and are not visible in the observation; what a policy may rely on is the tier's
    ``obstacle_max_speed`` [m/s] and ``obstacle_max_acceleration`` [m/s^2], which every
    obstacle centre keeps at every instant (v0: its top speed and ``math.inf``, patrols and
    reflections turn instantly).

    ## Action Space
    ``Box(-1, 1, (6,), float32)``, one entry per joint (theta1, theta2, d3, d4, theta5, theta6).
    ``control_mode="position_increment"`` (default): joint target
    ``clip(q + action * max_velocity * control_dt, lower, upper)``; ``"velocity"``: joint
    velocity target ``action * max_velocity``. Either way the servo reaches the commanded
    velocity within the spec's acceleration limits. Actions outside [-1, 1] are clipped; a
    wrong shape or NaN/inf raises ``InvalidActionError`` and leaves the state unchanged.

    ## Observation Space
    ``Dict(observation, achieved_goal, desired_goal)`` (float32), layout in
    ``redarm_gym.envs.observation``: normalised joint positions and velocities, tool position,
    then one 11-entry slot per obstacle (present, is_box, position, velocity, half extents),
    ``tier.max_obstacles`` slots. ``achieved_goal`` = tool position [m], ``desired_goal`` =
    target position [m]. This is all an observation-only policy needs besides the arm model,
    the spaces, ``control_dt`` and the tier: joint positions and velocities, tool position,
    target, and each obstacle's shape, centre and centre velocity at the current instant. In
    v1 boxes are axis-aligned, so the slot describes the shape exactly (v0 boxes are yawed
    about z by an angle the slot omits). Precision: float32 rounding of the normalised
    entries, a relative error of at most 2^-24 (6e-8): under 1e-6 m for positions in the
    workspace, 6e-8 of the speed for velocities, 6e-8 of the half range for joints. No entry
    of a v1 env reaches the clipping bounds (positions stay in the workspace, speeds below the
    tier's bound).

    ## Rewards
    ``reward_type="dense"``: ``-||achieved_goal - desired_goal||`` [m] per step; ``"sparse"``:
    -1 per step, 0 once within ``success_tolerance``. A collision adds ``-collision_penalty``
    (default 1000: more than the discounted distance cost of a whole episode, ~10 m / (1 -
    0.99), so ending an episode by a collision never pays).
    ``compute_reward(achieved_goal, desired_goal, info)`` is vectorised (for HER).

    ## Starting State
    A seeded scenario (``redarm_gym.envs.scenarios``): a random collision-free start at rest, a
    reachable target (closed-form IK inside the limits, ``q_goal``), and ``n_obstacles``
    obstacles timed to cross the straight joint-space motion start -> ``q_goal`` at full speed.
    With the defaults, that naive motion, executed in the env at full speed
    (``StraightLinePolicy``), collides in 100 % of 500 seeds (0-499; every obstacle is timed
    to cross it, ``benchmarks/bench_env.py --naive 500``). Start and goal postures stay clear
    of every obstacle for the whole 15 s, and a collision-free solution exists: OMPL
    RRTConnect found a path around the obstacles' swept volumes for 50 of 50 seeds (0-49,
    2 s budget), and all 50 ran in the env to success without contact
    (``--solvable 50``; 30 s episodes there, the follower stops at every waypoint).
    With ``near_goal=True`` the target is 0.15-0.6 m from the start tool position and the
    obstacles are distractors aimed 0.5-1.5 m beyond contact with the arm (the scenario
    generator's ``hit_offset`` does not apply there; ``ScenarioConfig`` rejects a non-default
    one). The v1 tiers draw start and goal the same way and their obstacles as
    ``redarm_gym.envs.tier_scenarios`` says: the same crossings of the naive motion made by the
    tier's behaviours, kept clear of the start and goal postures for the tier's
    ``start_clear_time`` / ``goal_clear_time``, plus the adversarial tier's walkers.

    ## Episode End
    Terminated on a collision of the arm with an obstacle, the floor or itself (checked at every
    physics substep, 12.5 ms by default and at most ``MAX_SUBSTEP`` = 0.05 s, so nothing can
    pass through an obstacle of the default sizes unseen; ``info["collision"] = True``) or on
    success: the tool within ``success_tolerance`` (default 0.05 m) of the target without
    collision, and in v1 also slower than ``tier.success_speed`` (0.05 m/s: arrive and stop;
    ``info["tool_speed"]`` [m/s], the norm of the tool's linear velocity J(q) qd, is reported
    by every env). Truncated after ``max_episode_steps`` (300 = 15 s at 20 Hz) by ``gym.make``'s
    ``TimeLimit``.

    ## Arguments
    ``gym.make("redarm_gym/Avoid-v0", render_mode=None, n_obstacles=3,
    obstacle_shape="mixed", obstacle_motion="patrol", obstacle_speed_range=(0.2, 0.6),
    obstacle_size_range=(0.3, 0.6), reward_type="dense", control_mode="position_increment",
    control_freq=20.0, physics_substeps=4, success_tolerance=0.05, collision_penalty=1000.0,
    near_goal=False, render_width=480, render_height=360, tier=None)``. ``obstacle_shape`` in
    {"sphere", "box", "mixed"}; ``obstacle_motion`` in {"patrol", "constant_velocity",
    "static", "mixed"}; sizes are sphere radii / box half extents [m]; speeds [m/s];
    ``control_freq`` [Hz]. ``near_goal=True`` with ``n_obstacles=0`` is the easy variant
    ``redarm_gym/Reach-v0``. ``reset(options={"scenario": Scenario})`` replays a given scenario.
    ``tier``: None (v0: the keywords above set the obstacles), a name of
    ``redarm_gym.envs.tiers.TIERS`` or a ``Tier`` (the v1 ids pass their tier's name; change a
    tier with ``dataclasses.replace``; the v0 obstacle keywords must then keep their
    defaults). ``info``: ``is_success``, ``collision``, ``min_clearance`` (arm-obstacle signed
    distance at the end of the step [m], capped at 5 m, inf without obstacles), ``path_length``
    (joint-space length so far, Euclidean over the mixed [rad, m] vector), ``ee_error`` [m],
    ``tool_speed`` [m/s].

    ## Rendering
    ``"rgb_array"``: TinyRenderer frames, the camera aimed at each reset so the base, the start
    and goal postures, the target (green sphere) and the obstacles (red) are in view.
    ``"human"``: the PyBullet GUI (needs a display).

    ## Version History
    * v0: initial version.
    * v1: tiers (``tier``) with bounded-acceleration obstacle behaviours, axis-aligned boxes,
      arrive-and-stop success; ``info["tool_speed"]`` (reported by v0 too).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"],
                                          "render_fps": 20}

    def __init__(self, render_mode: str | None = None, n_obstacles: int = 3,
                 obstacle_shape: str = "mixed", obstacle_motion: str = "patrol",
                 obstacle_speed_range: tuple[float, float] = (0.2, 0.6),
                 obstacle_size_range: tuple[float, float] = (0.3, 0.6),
                 reward_type: str = "dense", control_mode: str = "position_increment",
                 control_freq: float = 20.0, physics_substeps: int = 4,
                 success_tolerance: float = 0.05, collision_penalty: float = 1000.0,
                 near_goal: bool = False, render_width: int = 480,
                 render_height: int = 360, tier: Tier | str | None = None) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise EnvConfigError(
                f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        if render_mode == "human" and sys.platform.startswith("linux") \
                and not os.environ.get("DISPLAY"):
            raise EnvConfigError("render_mode='human' opens the PyBullet GUI and needs a display "
                                 "(DISPLAY is not set); use 'rgb_array' on a headless machine")
        self.render_mode = render_mode
        self._init_kwargs = {
            "render_mode": render_mode, "n_obstacles": n_obstacles,
            "obstacle_shape": obstacle_shape, "obstacle_motion": obstacle_motion,
            "obstacle_speed_range": obstacle_speed_range,
            "obstacle_size_range": obstacle_size_range, "reward_type": reward_type,
            "control_mode": control_mode, "control_freq": control_freq,
            "physics_substeps": physics_substeps, "success_tolerance": success_tolerance,
            "collision_penalty": collision_penalty, "near_goal": near_goal,
            "render_width": render_width, "render_height": render_height, "tier": tier,
        }
        self.reward_type = parse_choice(RewardType, reward_type, "reward_type")
        self.control_mode = parse_choice(ControlMode, control_mode, "control_mode")
        self.control_dt = 1.0 / float(_positive(control_freq, "control_freq"))
        self.physics_substeps = int(_positive(physics_substeps, "physics_substeps", True))
        if self.control_dt / self.physics_substeps > MAX_SUBSTEP + 1e-12:
            raise EnvConfigError(
                f"a physics substep of {self.control_dt / self.physics_substeps:.3f} s is longer "
                f"than {MAX_SUBSTEP} s (contacts could be missed): raise physics_substeps to at "
                f"least {math.ceil(self.control_dt / MAX_SUBSTEP)} for control_freq={control_freq}")
        self.success_tolerance = float(_positive(success_tolerance, "success_tolerance"))
        penalty = collision_penalty
        if isinstance(penalty, bool) or not isinstance(penalty, int | float) or not (
                math.isfinite(penalty) and penalty >= 0):
            raise EnvConfigError(f"collision_penalty must be a finite number >= 0, got {penalty!r}")
        self.collision_penalty = float(penalty)
        self.render_width = int(_positive(render_width, "render_width", True))
        self.render_height = int(_positive(render_height, "render_height", True))
        self.scenario_config = ScenarioConfig(
            n_obstacles=n_obstacles, obstacle_shape=obstacle_shape,
            obstacle_motion=obstacle_motion, speed_range=obstacle_speed_range,
            size_range=obstacle_size_range, near_goal=near_goal)
        self.tier = _resolve_tier(tier, self.scenario_config)
        self._place = None
        if not self.tier.is_v0:
            self.scenario_config = scenario_config(self.tier)
        self.success_speed = self.tier.success_speed
        self.metadata = {**type(self).metadata, "render_fps": round(1.0 / self.control_dt)}

        self.arm = RedArm()
        self.checker = CollisionChecker(self.arm)
        self._scenario_checker = CollisionChecker(
            self.arm, margin=self.scenario_config.clearance_margin)
        self._world = World(self.arm.pybullet_urdf_path(), gui=render_mode == "human",
                            visual=render_mode is not None)
        n_slots = self.tier.max_obstacles
        self._obs = obs_layout.ObservationBuilder(self.arm.lower, self.arm.upper,
                                                  self.arm.max_velocity, n_slots)
        self.observation_space = obs_layout.make_space(n_slots)
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)

        self.obstacles: list[MovingObstacle] = []
        self.scenario: Scenario | None = None
        self.q = self.arm.q_home.copy()
        self.qd = np.zeros(6)
        self.q_goal = self.arm.q_home.copy()
        self.goal_position = np.zeros(3)
        self.sim_time = 0.0
        self.path_length = 0.0
        self.collided = False
        self.last_contacts: list[Contact] = []
        self._dt_sub = self.control_dt / self.physics_substeps
        self._ticks_per_step = self.physics_substeps
        self._tick = 0
        self._track_pos = np.zeros((0, 0, 3))
        self._track_vel = np.zeros((0, 0, 3))
        self._tool = self.arm.fk(self.q)[:3, 3]
        if not self.tier.is_v0:
            self._place = place_obstacles(self.tier, self.arm, self._collision_free)

    # --- gymnasium API ------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode: a new seeded scenario, or ``options["scenario"]`` replayed.

        Returns ``(observation, info)``: the goal-conditioned observation dict (float32; joint
        positions and velocities normalised, tool and target positions [m], obstacle slots) and
        ``info`` as after a step (``is_success``, ``collision``, ``min_clearance`` [m],
        ``path_length``, ``ee_error`` [m]). The arm is at rest at ``q_start``; ``sim_time`` = 0 s.
        Raises ``EnvConfigError`` for unknown options or a scenario that does not fit the env,
        ``ScenarioGenerationError`` if no scenario can be drawn for the configuration.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        scenario = options.pop("scenario", None)
        if options:
            raise EnvConfigError(f"unknown reset options {sorted(options)}; allowed: 'scenario'")
        if scenario is None:
            scenario = generate(self.np_random, self.arm, self.scenario_config,
                                self._collision_free, self._place)
        elif not isinstance(scenario, Scenario):
            raise EnvConfigError(f"options['scenario'] must be a Scenario, got {scenario!r}")
        elif len(scenario.obstacles) > self.tier.max_obstacles:
            raise EnvConfigError(f"the scenario has {len(scenario.obstacles)} obstacles, the env "
                                 f"{self.tier.max_obstacles} slots")
        elif not (self.arm.within_limits(scenario.q_start)
                  and self.arm.within_limits(scenario.q_goal)):
            raise EnvConfigError("the scenario's q_start and q_goal must be inside the joint "
                                 f"limits [{self.arm.lower}, {self.arm.upper}]")
        self.scenario = scenario
        self.obstacles = list(scenario.obstacles)
        self.q = scenario.q_start.astype(np.float64).copy()
        self.qd = np.zeros(6)
        self.q_goal = scenario.q_goal.copy()
        self.goal_position = scenario.goal_position.copy()
        self.sim_time = 0.0
        self.path_length = 0.0
        self.collided = False
        shapes = [ob.shape for ob in self.obstacles]
        self._world.set_obstacles(shapes)
        self._obs.set_obstacle_shapes(shapes)
        self._world.set_robot_state(self.q, self.qd)
        if self.render_mode is not None:
            self._aim_camera()
        self._tick = 0
        self._track_pos = np.zeros((len(shapes), 0, 3))
        self._track_vel = np.zeros((len(shapes), 0, 3))
        self._extend_track(self._ticks_per_step * _TRACK_CHUNK_STEPS)
        self.last_contacts = self._world.contacts()
        self.collided = bool(self.last_contacts)
        observation = self._observation()
        return observation, self._info()

    def step(self, action: object) -> tuple[dict[str, np.ndarray], float, bool, bool,
                                            dict[str, Any]]:
        """Advance one control period (``control_dt`` [s], ``physics_substeps`` servo substeps).

        Returns ``(observation, reward, terminated, truncated, info)``: the observation as in
        ``reset``; the reward (dense: minus the tool-target distance [m]; sparse: -1 or 0; minus
        ``collision_penalty`` on a collision); ``terminated`` on a collision or success;
        ``truncated`` is always False here (``gym.make``'s ``TimeLimit`` truncates); ``info``
        as in ``reset``. The substeps stop at the first contact. Raises
        ``InvalidActionError`` (state unchanged) for a wrong shape or NaN/inf.
        """
        a = self._check_action(action)
        arm = self.arm
        v_cmd = command_velocity(a, self.q, self.control_mode is ControlMode.VELOCITY,
                                 self.control_dt, arm.lower, arm.upper, arm.max_velocity)
        n_sub = self.physics_substeps
        if self._tick + n_sub >= self._track_pos.shape[1]:
            self._extend_track(self._ticks_per_step * _TRACK_CHUNK_STEPS)
        q_before = self.q.copy()
        contacts: list[Contact] = []
        for _ in range(n_sub):
            servo_substep(self.q, self.qd, v_cmd, self._dt_sub, arm.lower, arm.upper,
                          arm.max_acceleration)
            self._tick += 1
            self._world.set_robot_state(self.q, self.qd)
            if self.obstacles:
                self._world.move_obstacles(self._track_pos[:, self._tick])
            contacts = self._world.contacts()
            if contacts:
                break
        self.sim_time = self._tick * self._dt_sub
        self.last_contacts = contacts
        self.collided = self.collided or bool(contacts)
        self.path_length += float(np.linalg.norm(self.q - q_before))
        observation = self._observation()
        info = self._info()
        reward = float(self.compute_reward(observation["achieved_goal"],
                                           observation["desired_goal"], info))
        terminated = bool(info["collision"] or info["is_success"])
        if self.render_mode == "human":
            self.render()
        return observation, reward, terminated, False, info

    def compute_reward(self, achieved_goal: object, desired_goal: object,
                       info: Mapping[str, Any] | Sequence[Mapping[str, Any]] | np.ndarray | None
                       ) -> np.ndarray | float:
        """Reward of (achieved, desired) goals (..., 3) [m]; ``info``: a dict or array of dicts.

        dense: -distance [m]; sparse: -(distance > success_tolerance); minus
        ``collision_penalty`` where ``info["collision"]``.
        """
        d = np.linalg.norm(np.asarray(achieved_goal, dtype=np.float64)
                           - np.asarray(desired_goal, dtype=np.float64), axis=-1)
        if self.reward_type is RewardType.DENSE:
            reward = -d
        else:
            reward = -(d > self.success_tolerance).astype(np.float64)
        if info is not None:
            if isinstance(info, Mapping):
                collided = np.asarray(bool(info.get("collision", False)))
            else:
                collided = np.array([bool(i.get("collision", False)) for i in np.ravel(info)])
                collided = collided.reshape(np.shape(info))
            reward = reward - self.collision_penalty * collided
        return reward

    def render(self) -> np.ndarray | None:
        """An RGB frame (height, width, 3) for ``"rgb_array"``; ``None`` otherwise."""
        if self.render_mode == "rgb_array":
            return self._world.render(self.render_width, self.render_height)
        return None

    def obstacle_clearances(self) -> np.ndarray:
        """Signed distance [m] of the arm to each obstacle now (PyBullet), capped at 5 m."""
        return np.asarray(self._world.obstacle_distances(CLEARANCE_QUERY), dtype=np.float64)

    def project_to_frame(self, points: object) -> np.ndarray:
        """Pixel coordinates (N, 2) [column, row] in a ``render()`` frame of world ``points``
        (N, 3) [m] (for drawing on frames); NaN for points behind the camera."""
        return self._world.project(np.asarray(points, dtype=np.float64), self.render_width,
                                   self.render_height)

    def close(self) -> None:
        """Release the PyBullet client (idempotent); returns None."""
        self._world.close()

    # --- pickling (subprocess vector envs, deepcopy) ----------------------------------------
    _STATE = ("scenario", "obstacles", "q", "qd", "q_goal", "goal_position", "sim_time",
              "path_length", "collided", "last_contacts", "_tick", "_track_pos", "_track_vel",
              "_tool")

    def __getstate__(self) -> dict[str, Any]:
        """Constructor arguments, RNG and episode state; the PyBullet client is not pickled."""
        state = {name: getattr(self, name) for name in self._STATE}
        rng = self._np_random
        state["_rng_state"] = None if rng is None else rng.bit_generator.state
        state["_np_random_seed"] = self._np_random_seed
        return {"kwargs": self._init_kwargs, "state": state}

    def __setstate__(self, data: dict[str, Any]) -> None:
        """Rebuild the env in a new PyBullet client and restore the pickled episode state."""
        self.__init__(**data["kwargs"])
        state = dict(data["state"])
        rng_state = state.pop("_rng_state")
        self._np_random_seed = state.pop("_np_random_seed")
        if rng_state is not None:
            self._np_random = np.random.Generator(np.random.PCG64())
            self._np_random.bit_generator.state = rng_state
        for name, value in state.items():
            setattr(self, name, value)
        if self.scenario is not None:
            shapes = [ob.shape for ob in self.obstacles]
            self._world.set_obstacles(shapes)
            self._obs.set_obstacle_shapes(shapes)
            self._world.set_robot_state(self.q, self.qd)
            if self.obstacles:
                self._world.move_obstacles(self._track_pos[:, self._tick])
            self.last_contacts = self._world.contacts()

    # --- helpers ------------------------------------------------------------------------------
    def _collision_free(self, q: np.ndarray, obstacles: Sequence[MovingObstacle],
                        times: np.ndarray | None) -> np.ndarray:
        return ~np.asarray(self._scenario_checker.in_collision(q, obstacles, times=times))

    def _check_action(self, action: object) -> np.ndarray:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidActionError(f"action must be 6 numbers, got {action!r}") from None
        if a.shape != (6,):
            raise InvalidActionError(f"action must have shape (6,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise InvalidActionError(f"action contains NaN or inf: {a}")
        return np.clip(a, -1.0, 1.0)

    def tool_position(self) -> np.ndarray:
        """Current tool position in the base frame [m], (3,) (a copy of the FK cached at the
        last reset/step)."""
        return self._tool.copy()

    def _aim_camera(self) -> None:
        """Frame the base, the start and goal postures, the target and the obstacles at t = 0."""
        arm_points = self.arm.link_poses(np.stack([self.q, self.q_goal]))[..., :3, 3]
        points = [np.zeros((1, 3)), arm_points.reshape(-1, 3), self.goal_position[None]]
        for ob in self.obstacles:
            points.append(ob.position_at(np.linspace(0.0, 5.0, 6)))
        self._world.frame_camera(np.concatenate(points))
        self._world.set_goal_marker(self.goal_position)

    def _extend_track(self, n_ticks: int) -> None:
        """Append the obstacles' centres and velocities at the next ``n_ticks`` substep times."""
        start = self._track_pos.shape[1]
        t = np.arange(start, start + n_ticks) * self._dt_sub
        pos = np.zeros((len(self.obstacles), n_ticks, 3))
        vel = np.zeros((len(self.obstacles), n_ticks, 3))
        for i, ob in enumerate(self.obstacles):
            pos[i], vel[i] = ob.position_at(t), ob.velocity_at(t)
        self._track_pos = np.concatenate([self._track_pos, pos], axis=1)
        self._track_vel = np.concatenate([self._track_vel, vel], axis=1)

    def _observation(self) -> dict[str, np.ndarray]:
        self._tool = self.arm.fk(self.q)[:3, 3]
        tick = self._tick
        return self._obs.build(self.q, self.qd, self._tool, self._track_pos[:, tick],
                               self._track_vel[:, tick], self.goal_position)

    def _info(self) -> dict[str, Any]:
        ee_error = float(np.linalg.norm(self._tool - self.goal_position))
        clearance = (self._world.obstacle_distance(CLEARANCE_QUERY) if self.obstacles
                     else math.inf)
        tool_speed = float(np.linalg.norm(self.arm.jacobian(self.q)[:3] @ self.qd))
        stopped = self.success_speed is None or tool_speed < self.success_speed
        return {
            "is_success": bool(ee_error <= self.success_tolerance and stopped
                               and not self.collided),
            "tool_speed": tool_speed,
            "collision": bool(self.collided),
            "min_clearance": clearance,
            "path_length": self.path_length,
            "ee_error": ee_error,
        }


_OBSTACLE_KWARGS = ("n_obstacles", "obstacle_shape", "obstacle_motion", "obstacle_speed_range",
                    "obstacle_size_range", "near_goal")


def _resolve_tier(tier: Tier | str | None, config: ScenarioConfig) -> Tier:
    """The env's tier: ``Tier.for_v0(config)`` without one, else the named or given tier, which
    then sets the obstacles (the v0 obstacle keywords must keep their defaults)."""
    if tier is None:
        return Tier.for_v0(config)
    if isinstance(tier, str):
        if tier not in TIERS:
            raise EnvConfigError(f"tier must be a Tier or one of {sorted(TIERS)}, got {tier!r}")
        tier = TIERS[tier]
    elif not isinstance(tier, Tier):
        raise EnvConfigError(f"tier must be a Tier or one of {sorted(TIERS)}, got {tier!r}")
    default = ScenarioConfig()
    changed = [name for name, field in zip(
        _OBSTACLE_KWARGS, ("n_obstacles", "obstacle_shape", "obstacle_motion", "speed_range",
                           "size_range", "near_goal"), strict=True)
        if getattr(config, field) != getattr(default, field)]
    if changed:
        raise EnvConfigError(
            f"{', '.join(changed)} set the v0 obstacles; with tier={tier.name!r} change them in "
            "the tier instead: tier=dataclasses.replace(redarm_gym.envs.tiers.TIERS[name], ...)")
    return tier
