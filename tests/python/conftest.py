"""Shared fixtures of the esg Python tests: the shipped planar 3R robot and the real robots of the
``example-robot-data`` package (located inside the installed package, never copied into the repo)."""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass
from pathlib import Path
from typing import List

import numpy as np
import pytest

import esg

REPO = Path(__file__).resolve().parents[2]
PLANAR3R = REPO / "data" / "planar3r.urdf"


def robots_dir() -> Path:
    """The ``robots`` directory of the installed example-robot-data package."""
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


@dataclass(frozen=True)
class RealRobot:
    """A robot of example-robot-data: its URDF, TCP link, and the joints off the base-TCP chain
    (esg freezes them at zero; Pinocchio's model is reduced by locking them at zero)."""

    name: str
    relpath: str
    tcp: str
    off_chain_joints: tuple = ()

    @property
    def path(self) -> Path:
        return robots_dir() / self.relpath


PANDA = RealRobot(
    "panda",
    "panda_description/urdf/panda.urdf",
    "panda_hand_tcp",
    ("panda_finger_joint1", "panda_finger_joint2"),
)
UR5 = RealRobot("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0")
UR10 = RealRobot("ur10", "ur_description/urdf/ur10_robot.urdf", "tool0")
DOUBLE_PENDULUM = RealRobot(
    "double_pendulum_simple", "double_pendulum_description/urdf/double_pendulum_simple.urdf", "link3"
)
REAL_ROBOTS: List[RealRobot] = [PANDA, UR5, UR10, DOUBLE_PENDULUM]


def random_configurations(robot: esg.Robot, count: int, rng: np.random.Generator) -> np.ndarray:
    """(count, n) configurations uniformly within the joint limits ([-pi, pi] where a joint has none)."""
    limits = robot.position_limits
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], np.pi)
    return rng.uniform(lo, hi, size=(count, robot.dof))


def random_unit_vectors(count: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    u = rng.normal(size=(count, dim))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20210501)


@pytest.fixture(scope="session")
def planar3r() -> esg.Robot:
    return esg.Robot.from_urdf(PLANAR3R)
