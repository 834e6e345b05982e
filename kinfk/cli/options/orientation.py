"""How the command line writes a rotation: the quaternion's order (``--quat wxyz|xyzw``) and the
unit of roll-pitch-yaw (``--deg``: degrees). Every label says which: ``quat_wxyz`` or
``quat_xyzw``, ``rpy`` (radians, as before) or ``rpy_deg``; CSV columns ``qw,qx,qy,qz`` or
``qx,qy,qz,qw``, ``roll,pitch,yaw`` or ``roll_deg,pitch_deg,yaw_deg``.

wxyz is kinfk's own order (and MuJoCo's, transforms3d's); xyzw is ROS's, scipy's, pybullet's and
pinocchio's XYZQUAT's. Either way w >= 0.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

import numpy as np

from ... import transforms

_XYZW = [1, 2, 3, 0]  # wxyz -> xyzw


def add_quat_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--quat",
        choices=transforms.QUAT_ORDERS,
        help="quaternion order of the output: wxyz (default; kinfk, MuJoCo) or xyzw (ROS, scipy, pybullet, pinocchio);"
        " labels, CSV columns and JSON keys say which (quat_wxyz, quat_xyzw)",
    )


@dataclass(frozen=True)
class Orientation:
    """The rotation conventions of an output: quaternion order and rpy unit."""

    quat: str = "wxyz"
    degrees: bool = False

    @classmethod
    def of(cls, args: argparse.Namespace) -> Orientation:
        return cls(getattr(args, "quat", None) or "wxyz", bool(getattr(args, "deg", False)))

    @property
    def quat_key(self) -> str:
        """``quat_wxyz`` or ``quat_xyzw``."""
        return f"quat_{self.quat}"

    @property
    def rpy_key(self) -> str:
        """``rpy`` (radians) or ``rpy_deg``."""
        return "rpy_deg" if self.degrees else "rpy"

    @property
    def quat_columns(self) -> tuple[str, ...]:
        """``qw, qx, qy, qz`` or ``qx, qy, qz, qw``."""
        return tuple(f"q{c}" for c in self.quat)

    @property
    def rpy_columns(self) -> tuple[str, ...]:
        return tuple(f"{c}_deg" if self.degrees else c for c in ("roll", "pitch", "yaw"))

    def quaternion(self, R: np.ndarray) -> np.ndarray:
        """The unit quaternions (..., 4) of rotations (..., 3, 3), w >= 0, in this order."""
        wxyz = transforms.as_quaternion_wxyz(R)
        return wxyz[..., _XYZW] if self.quat == "xyzw" else wxyz

    def rpy(self, R: np.ndarray) -> np.ndarray:
        """Roll, pitch, yaw (..., 3) of rotations (..., 3, 3), in radians or degrees."""
        rpy = transforms.as_rpy(R)
        return np.degrees(rpy) if self.degrees else rpy

    def record(self, T: np.ndarray) -> dict[str, list[Any]]:
        """JSON-ready pose of one (4, 4) transform: matrix, xyz, the quaternion, rpy (full precision)."""
        return {
            "matrix": T.tolist(),
            "xyz": T[:3, 3].tolist(),
            self.quat_key: self.quaternion(T[:3, :3]).tolist(),
            self.rpy_key: self.rpy(T[:3, :3]).tolist(),
        }


DEFAULT_ORIENTATION = Orientation()  # wxyz, rpy in radians: what kinfk wrote before --quat and --deg
