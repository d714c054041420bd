"""``World``: the one owner of a PyBullet client (nothing else in the env imports pybullet).

Each instance connects its own client (DIRECT, or GUI for ``render_mode="human"``), loads the
arm's URDF once (the env passes ``RedArm.pybullet_urdf_path()``, exact capsules: PyBullet only
approximates the standard URDF's cylinders), adds the floor plane z = 0 and, per scenario, the
obstacle bodies. The joints and obstacles are placed kinematically
(``set_robot_state``, ``move_obstacles``); ``contacts`` runs PyBullet's collision detection and
returns the contacts between the arm and the obstacles, the floor and itself (the ground truth
of the env). Link indices follow the spec convention: 0 = base, i = 1..6 = ``spec.LINKS[i - 1]``
(PyBullet link index i - 1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pybullet as pb

from redarm_gym.collision.primitives import Box, Sphere
from redarm_gym.robot import spec

_ROBOT_GROUP, _FLOOR_GROUP, _OBSTACLE_GROUP = 1, 2, 4
_OBSTACLE_RGBA = (0.85, 0.25, 0.2, 0.9)
_FLOOR_RGBA = (0.75, 0.75, 0.72, 1.0)
_GOAL_RGBA = (0.1, 0.8, 0.2, 1.0)
_PARKED = (0.0, 0.0, -1000.0)  # [m] where unused obstacle bodies wait (5 m apart along x)
_MAX_PARKED = 160  # more unused bodies are removed instead
_FOV_DEG = 45.0


class Contact(NamedTuple):
    """A contact of the arm: ``kind`` in {"obstacle", "floor", "self"}, spec link indices.

    ``other`` is the obstacle index (kind "obstacle"), the other arm link ("self") or -1
    ("floor"); ``distance`` is PyBullet's signed contact distance [m] (<= 0).
    """

    kind: str
    link: int
    other: int
    distance: float


def quaternion_from_matrix(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) unit quaternion of a proper 3x3 rotation matrix (sign-copy method)."""
    m = np.asarray(rotation, dtype=np.float64)
    d0, d1, d2 = m[0, 0], m[1, 1], m[2, 2]
    w = 0.5 * math.sqrt(max(0.0, 1.0 + d0 + d1 + d2))
    x = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 + d0 - d1 - d2)), m[2, 1] - m[1, 2])
    y = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 - d0 + d1 - d2)), m[0, 2] - m[2, 0])
    z = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 - d0 - d1 + d2)), m[1, 0] - m[0, 1])
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / n, y / n, z / n, w / n)


class World:
    """A PyBullet world holding the arm, the floor and the current obstacles.

    ``gui=True`` opens the PyBullet GUI; otherwise a DIRECT client (headless). ``visual``
    adds visual shapes to the obstacles (needed for rendered frames only).
    """

    def __init__(self, urdf_path: Path, gui: bool = False, visual: bool = False) -> None:
        self._cid = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self._cid < 0:
            raise RuntimeError("could not connect to PyBullet (is another GUI client open?)")
        self.visual = visual or gui
        cid = self._cid
        flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        self.robot = pb.loadURDF(str(urdf_path), useFixedBase=True, flags=flags,
                                 physicsClientId=cid)
        n = pb.getNumJoints(self.robot, physicsClientId=cid)
        names = [pb.getJointInfo(self.robot, j, physicsClientId=cid)[12].decode() for j in range(n)]
        expected = [link.name for link in spec.LINKS]
        if names != expected:
            raise RuntimeError(f"URDF links {names} do not match the spec links {expected}")
        self.n_joints = n
        self._joint_indices = list(range(n))
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        plane_vis = -1
        if self.visual:
            plane_vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=(15, 15, 0.001),
                                             rgbaColor=_FLOOR_RGBA, physicsClientId=cid)
        self.floor = pb.createMultiBody(0.0, plane, plane_vis, physicsClientId=cid)
        for link in range(-1, n):
            pb.setCollisionFilterGroupMask(self.robot, link, _ROBOT_GROUP,
                                           _ROBOT_GROUP | _FLOOR_GROUP | _OBSTACLE_GROUP,
                                           physicsClientId=cid)
        pb.setCollisionFilterGroupMask(self.floor, -1, _FLOOR_GROUP, _ROBOT_GROUP,
                                       physicsClientId=cid)
        for a, b in spec.SELF_COLLISION_EXCLUDED:
            pb.setCollisionFilterPair(self.robot, self.robot, a - 1, b - 1, 0, physicsClientId=cid)
        for a in spec.FLOOR_EXCLUDED:
            pb.setCollisionFilterPair(self.robot, self.floor, a - 1, -1, 0, physicsClientId=cid)
        self._obstacle_bodies: list[int] = []
        self._obstacle_keys: list[tuple] = []
        self._shape_cache: dict[tuple, tuple[int, int]] = {}
        self._pool: dict[tuple, list[int]] = {}
        self._n_parked = 0
        self._goal_marker = -1
        self._camera: tuple = ((3.5, 0.0, 2.5), 14.0, 35.0, -22.0)
        self._body_to_obstacle: dict[int, int] = {}
        self._orientations: list[tuple[float, float, float, float]] = []

    # --- state ------------------------------------------------------------------------------
    def set_robot_state(self, q: Sequence[float], qd: Sequence[float] | None = None) -> None:
        """Place the joints at q [rad|m] (with velocities qd, default zero)."""
        qd = [0.0] * self.n_joints if qd is None else qd
        pb.resetJointStatesMultiDof(self.robot, self._joint_indices, [[float(x)] for x in q],
                                    [[float(v)] for v in qd], physicsClientId=self._cid)

    @staticmethod
    def _shape_key(shape: Sphere | Box) -> tuple:
        if isinstance(shape, Box):
            return ("box", *shape.half_extents.tolist())
        if isinstance(shape, Sphere):
            return ("sphere", shape.radius)
        raise TypeError(f"obstacle is a {type(shape).__name__}, not a Sphere or Box")

    def _shape(self, key: tuple) -> tuple[int, int]:
        """(collision, visual) shape ids for a shape key, created once per size.

        PyBullet cannot free the shape of a removed body, so shapes and bodies are kept and
        reused by their exact size (scenario sizes are quantised, which bounds the cache).
        """
        cid = self._cid
        ids = self._shape_cache.get(key)
        if ids is None:
            if key[0] == "box":
                geom = {"shapeType": pb.GEOM_BOX, "halfExtents": list(key[1:])}
            else:
                geom = {"shapeType": pb.GEOM_SPHERE, "radius": key[1]}
            col = pb.createCollisionShape(**geom, physicsClientId=cid)
            vis = (pb.createVisualShape(**geom, rgbaColor=_OBSTACLE_RGBA, physicsClientId=cid)
                   if self.visual else -1)
            ids = self._shape_cache[key] = (col, vis)
        return ids

    def set_obstacles(self, shapes: Sequence[Sphere | Box]) -> None:
        """Replace the obstacle bodies by ``shapes`` (their geometry and pose at t = 0).

        Bodies of a size seen before are taken from a pool of parked bodies (creating a body
        costs ~0.3 ms); parked bodies sit far below the floor, apart, with collisions disabled;
        at most ``_MAX_PARKED`` are kept.
        """
        cid = self._cid
        for key, body in zip(self._obstacle_keys, self._obstacle_bodies, strict=True):
            if self._n_parked >= _MAX_PARKED:
                pb.removeBody(body, physicsClientId=cid)  # its shape stays cached
                continue
            pb.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=cid)
            # parked apart from each other: overlapping AABBs would cost broadphase time
            parked = (_PARKED[0] + 5.0 * body, _PARKED[1], _PARKED[2])
            pb.resetBasePositionAndOrientation(body, parked, (0.0, 0.0, 0.0, 1.0),
                                               physicsClientId=cid)
            self._pool.setdefault(key, []).append(body)
            self._n_parked += 1
        self._obstacle_bodies, self._obstacle_keys, self._orientations = [], [], []
        self._body_to_obstacle = {}
        for k, shape in enumerate(shapes):
            key = self._shape_key(shape)
            orn = (quaternion_from_matrix(shape.rotation) if isinstance(shape, Box)
                   else (0.0, 0.0, 0.0, 1.0))
            free = self._pool.get(key)
            if free:
                body = free.pop()
                self._n_parked -= 1
                pb.resetBasePositionAndOrientation(body, shape.center.tolist(), orn,
                                                   physicsClientId=cid)
            else:
                col, vis = self._shape(key)
                body = pb.createMultiBody(0.0, col, vis, basePosition=shape.center.tolist(),
                                          baseOrientation=orn, physicsClientId=cid)
                # Bullet's default margin rounds box edges (0.7 mm at a 1 m box's corner)
                pb.changeDynamics(body, -1, collisionMargin=0.0, physicsClientId=cid)
            pb.setCollisionFilterGroupMask(body, -1, _OBSTACLE_GROUP, _ROBOT_GROUP,
                                           physicsClientId=cid)
            self._obstacle_bodies.append(body)
            self._obstacle_keys.append(key)
            self._orientations.append(orn)
            self._body_to_obstacle[body] = k

    def move_obstacles(self, positions: np.ndarray) -> None:
        """Place obstacle k's centre at positions[k] [m] (orientations stay as created)."""
        cid = self._cid
        for body, p, orn in zip(self._obstacle_bodies, positions.tolist(), self._orientations,
                                strict=True):
            pb.resetBasePositionAndOrientation(body, p, orn, physicsClientId=cid)

    # --- queries ----------------------------------------------------------------------------
    def contacts(self) -> list[Contact]:
        """Contacts (signed distance <= 0) of the arm with obstacles, floor and itself."""
        pb.performCollisionDetection(physicsClientId=self._cid)
        out = []
        for c in pb.getContactPoints(bodyA=self.robot, physicsClientId=self._cid):
            if c[8] > 0.0:
                continue
            other_body = c[2]
            if other_body == self.robot:
                out.append(Contact("self", c[3] + 1, c[4] + 1, c[8]))
            elif other_body == self.floor:
                out.append(Contact("floor", c[3] + 1, -1, c[8]))
            else:
                out.append(Contact("obstacle", c[3] + 1, self._body_to_obstacle[other_body], c[8]))
        return out

    def obstacle_distance(self, max_distance: float) -> float:
        """Smallest signed distance [m] between the arm and any obstacle, capped at max_distance.

        Uses the collision state of the last ``contacts`` call (positions set since then
        are taken into account).
        """
        return float(min([max_distance, *self.obstacle_distances(max_distance)]))

    def obstacle_distances(self, max_distance: float) -> list[float]:
        """Signed distance [m] between the arm and each obstacle, capped at max_distance."""
        return [float(min((c[8] for c in pb.getClosestPoints(self.robot, body, max_distance,
                                                               physicsClientId=self._cid)),
                          default=max_distance))
                for body in self._obstacle_bodies]

    def link_positions(self) -> np.ndarray:
        """World positions [m] of the URDF link frames (= DH frames {1}..{6}), (6, 3)."""
        states = pb.getLinkStates(self.robot, self._joint_indices, computeForwardKinematics=1,
                                  physicsClientId=self._cid)
        return np.array([s[4] for s in states])

    def set_goal_marker(self, position: Sequence[float]) -> None:
        """Show the target as a small green sphere (visual only: it has no collision shape)."""
        if not self.visual:
            return
        cid = self._cid
        if self._goal_marker < 0:
            vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=0.15, rgbaColor=_GOAL_RGBA,
                                       physicsClientId=cid)
            self._goal_marker = pb.createMultiBody(0.0, -1, vis, basePosition=list(position),
                                                   physicsClientId=cid)
        else:
            pb.resetBasePositionAndOrientation(self._goal_marker, list(position),
                                               (0.0, 0.0, 0.0, 1.0), physicsClientId=cid)

    def frame_camera(self, points: np.ndarray, yaw: float = 35.0, pitch: float = -22.0) -> None:
        """Aim the render camera so that all ``points`` (N, 3) [m] are in view."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        low, high = points.min(axis=0), points.max(axis=0)
        radius = max(0.5 * float(np.linalg.norm(high - low)), 2.0)
        self._camera = (tuple(0.5 * (low + high)),
                        0.9 * radius / math.tan(math.radians(0.5 * _FOV_DEG)), yaw, pitch)

    def _camera_lists(self, width: int, height: int) -> tuple[list[float], list[float]]:
        cid = self._cid
        target, distance, yaw, pitch = self._camera
        view = pb.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2,
                                                    physicsClientId=cid)
        proj = pb.computeProjectionMatrixFOV(_FOV_DEG, width / height, 0.1, 200.0,
                                             physicsClientId=cid)
        return view, proj

    def project(self, points: np.ndarray, width: int, height: int) -> np.ndarray:
        """Pixel coordinates (N, 2) [column, row] of world ``points`` (N, 3) [m] in a
        ``render(width, height)`` frame; points behind the camera get NaN."""
        view, proj = self._camera_lists(width, height)
        # PyBullet's matrices are column-major (OpenGL): transpose to act on row vectors
        m = np.asarray(proj, dtype=np.float64).reshape(4, 4).T @ np.asarray(
            view, dtype=np.float64).reshape(4, 4).T
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        clip = np.c_[p, np.ones(len(p))] @ m.T
        w = clip[:, 3:4]
        ndc = np.where(w > 1e-9, clip[:, :2] / np.where(w > 1e-9, w, 1.0), np.nan)
        return np.c_[(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height]

    def render(self, width: int, height: int) -> np.ndarray:
        """An RGB frame (height, width, 3) uint8 from TinyRenderer, camera of ``frame_camera``."""
        cid = self._cid
        view, proj = self._camera_lists(width, height)
        _, _, rgba, _, _ = pb.getCameraImage(width, height, view, proj,
                                             renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=cid)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()

    @property
    def connected(self) -> bool:
        """True until ``close``."""
        return self._cid >= 0 and pb.isConnected(physicsClientId=self._cid)

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # at interpreter shutdown pybullet may be gone already
            pass

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self._cid >= 0:
            if pb.isConnected(physicsClientId=self._cid):
                pb.disconnect(physicsClientId=self._cid)
            self._cid = -1
