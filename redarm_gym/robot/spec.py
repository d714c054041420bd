"""The arm's specification: the single source of truth for kinematics, dynamics, geometry, limits.

Table 1 of the seed paper (modified / Craig DH: a_{i-1}, alpha_{i-1}, d_i, theta_i) in SI units,
plus the values the paper does not give. Every value that is not in the paper is marked
``ASSUMPTION`` with a one-line reason. The URDF, the collision model and the dynamics are all
derived from this module; nothing else restates these numbers.

Joint vector: q = (theta1 [rad], theta2 [rad], d3 [m], d4 [m], theta5 [rad], theta6 [rad]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s^2] in the base frame {0}, z up


class JointType(str, Enum):
    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"


@dataclass(frozen=True)
class Capsule:
    """A capsule in a link frame: the set of points within ``radius`` [m] of segment p0-p1 [m]."""

    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class JointSpec:
    """One row of Table 1 plus the limits of the joint.

    ``d`` is the constant d_i of a revolute joint [m]; ``theta`` the constant theta_i of a
    prismatic joint [rad]. Limits are in rad (revolute) or m (prismatic) and their derivatives.
    """

    name: str
    type: JointType
    a_prev: float  # a_{i-1} [m]
    alpha_prev: float  # alpha_{i-1} [rad]
    d: float  # d_i [m] (revolute joints; 0 for prismatic)
    theta: float  # theta_i [rad] (prismatic joints; 0 for revolute)
    lower: float
    upper: float
    max_velocity: float
    max_acceleration: float
    max_jerk: float
    max_effort: float  # [N m] revolute, [N] prismatic


@dataclass(frozen=True)
class LinkSpec:
    """A moving link: its collision capsules and rigid-body parameters in its own DH frame.

    The inertia is derived from the capsules as uniform solid cylinders (see ``inertial``).
    """

    name: str
    mass: float  # [kg]
    capsules: tuple[Capsule, ...]


_DEG = math.pi / 180.0
_MM = 1e-3

# --- Table 1, in SI units (paper values, converted at the edge) -----------------------------
D1 = 1630 * _MM
D2 = 825 * _MM
D6 = -1330 * _MM  # sign as in Table 1 (docs/errata.md, erratum 3)

# Eq. (9) redundancy rule: S = d3 + d4 in [3275, 7325] mm, split from the initial posture.
D3_INITIAL = 1475 * _MM
D4_INITIAL = 3825 * _MM
S_INITIAL = D3_INITIAL + D4_INITIAL  # 5.300 m
S_RULE_MIN = 3275 * _MM
S_RULE_MAX = 7325 * _MM
D3_TRAVEL = 2300 * _MM
D4_TRAVEL = 1750 * _MM

JOINTS: tuple[JointSpec, ...] = (
    # ASSUMPTION (all rates/efforts): a large hydraulic boom is slow; rates chosen so a 90 deg
    # slew takes ~5 s, accelerations reach full speed in ~0.7 s, jerk ramps in ~0.2 s.
    JointSpec("theta1", JointType.REVOLUTE, 0.0, 0.0, D1, 0.0, -45 * _DEG, 45 * _DEG,
              max_velocity=0.35, max_acceleration=0.5, max_jerk=2.5,
              max_effort=1.2e5),  # ASSUMPTION: slewing drive, inertial load only (vertical axis)
    JointSpec("theta2", JointType.REVOLUTE, 0.0, -90 * _DEG, D2, 0.0, -135 * _DEG, -90 * _DEG,
              max_velocity=0.25, max_acceleration=0.35, max_jerk=1.75,
              max_effort=3.0e5),  # ASSUMPTION: luffing cylinder, 2.2x worst static load 134 kN m
    JointSpec("d3", JointType.PRISMATIC, 0.0, -90 * _DEG, 0.0, 0.0, 325 * _MM, 2625 * _MM,
              max_velocity=0.5, max_acceleration=0.8, max_jerk=4.0,
              max_effort=4.0e4),  # ASSUMPTION: telescoping cylinder, lifts the sections at 45 deg
    JointSpec("d4", JointType.PRISMATIC, 0.0, 0.0, 0.0, 0.0, 2950 * _MM, 5700 * _MM,
              max_velocity=0.5, max_acceleration=0.8, max_jerk=4.0,
              max_effort=2.5e4),  # ASSUMPTION: second telescoping cylinder, lighter load
    JointSpec("theta5", JointType.REVOLUTE, 0.0, 90 * _DEG, 0.0, 0.0, 0.0, 90 * _DEG,
              max_velocity=0.5, max_acceleration=1.0, max_jerk=5.0,
              max_effort=1.5e4),  # ASSUMPTION: wrist pitch, holds wrist+tool at 1.33 m
    JointSpec("theta6", JointType.REVOLUTE, 0.0, 90 * _DEG, D6, 0.0, -360 * _DEG, 360 * _DEG,
              max_velocity=1.0, max_acceleration=2.0, max_jerk=10.0,
              max_effort=3.0e3),  # ASSUMPTION: tool roll, small offset loads only
)

# --- Geometry and masses (ASSUMPTION: none are in the paper) --------------------------------
# Capsules are given in each link's own DH frame {i}. In {2} the boom points along +y; in {3}
# and {4} along +z; in {5} the wrist points along +y to the tool frame {6} at (0, 1.33, 0).
BASE = LinkSpec(
    "base", mass=0.0,  # fixed to the floor; mass irrelevant
    # ASSUMPTION: a squat pedestal 1.2 m wide, its lower half below the floor plane.
    capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.4), 0.6),),
)
LINKS: tuple[LinkSpec, ...] = (
    LinkSpec("column", mass=3000.0,  # ASSUMPTION: slewing column with turret, ~3 t
             capsules=(Capsule((0.0, 0.0, -1.1), (0.0, 0.0, 0.0), 0.45),
                       Capsule((0.0, 0.0, 0.0), (0.0, D2, 0.0), 0.35))),
    LinkSpec("boom_outer", mass=1500.0,  # ASSUMPTION: 2.9 m steel box boom, ~0.5 t/m
             capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 2.9, 0.0), 0.32),)),
    LinkSpec("boom_middle", mass=900.0,  # ASSUMPTION: 1st telescoping section, in the outer
             capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 2.95), 0.25),)),
    LinkSpec("boom_inner", mass=600.0,  # ASSUMPTION: 2nd telescoping section, in the middle
             capsules=(Capsule((0.0, 0.0, -2.9), (0.0, 0.0, 0.0), 0.19),)),
    LinkSpec("wrist", mass=250.0,  # ASSUMPTION: 1.33 m wrist arm to the tool flange
             capsules=(Capsule((0.0, 0.0, 0.0), (0.0, -D6, 0.0), 0.16),)),
    LinkSpec("tool", mass=150.0,  # ASSUMPTION: compact tool head at frame {6}
             capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.25), 0.18),)),
)

# Link index convention: 0 = base, 1..6 = LINKS[0..5] (link i moves with joint i).
# Pairs that touch by design and are never checked for self-collision:
#   adjacent links (i, i+1); the nested telescoping sections (2, 4) (inner slides inside outer);
#   (3, 5): the middle section's tip meets the wrist knuckle when d4 is at its minimum;
#   (1, 3), (1, 4): the back ends of the telescoping sections retract to the pivot, where they
#   meet the column's shoulder capsule (for d3 < 0.6 m), but they stay inside the outer boom
#   (r 0.32 m > 0.25 m > 0.19 m), which encloses them and is itself adjacent to the column.
SELF_COLLISION_EXCLUDED: frozenset[tuple[int, int]] = frozenset(
    {(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 6), (2, 4), (3, 5), (1, 3), (1, 4)}
)
# The base and the column cannot reach the floor; they stand on it by design.
FLOOR_EXCLUDED: frozenset[int] = frozenset({0, 1})

# The initial posture of the paper (Eq. (9)): mid-range for the revolute joints.
Q_HOME = np.array([0.0, -110 * _DEG, D3_INITIAL, D4_INITIAL, 45 * _DEG, 0.0])


def inertial(link: LinkSpec) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass [m] and inertia tensor about it [kg m^2] of a link, in its frame.

    ASSUMPTION: the mass is spread over the capsules as uniform solid cylinders (hemispherical
    caps ignored), each capsule's share proportional to its volume.
    """
    vols, coms, inertias = [], [], []
    for c in link.capsules:
        p0, p1 = np.asarray(c.p0), np.asarray(c.p1)
        axis = p1 - p0
        length = float(np.linalg.norm(axis))
        vols.append(math.pi * c.radius**2 * max(length, 1e-9))
        coms.append(0.5 * (p0 + p1))
        u = axis / length if length > 0 else np.array([0.0, 0.0, 1.0])
        i_axial = 0.5 * c.radius**2
        i_trans = (3 * c.radius**2 + length**2) / 12.0
        inertias.append(i_trans * np.eye(3) + (i_axial - i_trans) * np.outer(u, u))  # per kg
    w = np.asarray(vols) / np.sum(vols)
    masses = link.mass * w
    com = np.sum(w[:, None] * np.asarray(coms), axis=0)
    inertia = np.zeros((3, 3))
    for m, c_i, i_i in zip(masses, coms, inertias, strict=True):
        r = np.asarray(c_i) - com
        inertia += m * i_i + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))  # parallel axis
    return com, inertia
