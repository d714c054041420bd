"""The ``redarm`` command line: one subcommand per job."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _kinematics_demo(args: argparse.Namespace) -> int:
    import numpy as np

    from redarm_gym.robot import RedArm

    arm = RedArm()
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(arm.lower, arm.upper)
    pose = arm.fk(q)
    print("q      =", np.array2string(q, precision=4))
    print("tool p =", np.array2string(pose[:3, 3], precision=4), "m")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="redarm", description="Redundant boom manipulator: env, planners, trajectories."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the demo on the default scenario")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--out", default="out/demo")
    demo.set_defaults(func=_kinematics_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
