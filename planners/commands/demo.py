"""``redarm demo``: for now a kinematics demo (the full planning demo replaces it)."""

from __future__ import annotations

import argparse

NAME = "demo"
HELP = "run the demo on the default scenario"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="scenario seed")
    parser.add_argument("--out", default="out/demo", help="output folder")


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from redarm_gym.robot import RedArm

    arm = RedArm()
    q = np.random.default_rng(args.seed).uniform(arm.lower, arm.upper)
    print("q      =", np.array2string(q, precision=4))
    print("tool p =", np.array2string(arm.fk(q)[:3, 3], precision=4), "m")
    return 0
