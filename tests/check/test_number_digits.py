"""Numbers judged by their own digits (issue 23, item 3).

A principal moment of inertia that is negative beyond what rounding or truncating each written entry
to its digits explains is ``inertia-negative`` (an error), however few digits it has (``ixx="-0.1"``
with ``iyy``, ``izz`` positive); an exporter's ``-1.3e-20`` stays a zero. An axis or a quaternion
whose length is explained by truncating (or rounding) its printed digits is unit
(``0 0.707106 0.707106``, length 0.9999989); one that no unit vector prints as stays
``axis-not-unit`` / ``quat-not-unit``.

The expected verdicts are derived by hand from the digits (each case says how): a number with d
decimals stands for anything that rounds or truncates to it, so ``0.707106`` for [0.7071055,
0.707107] and ``-0.1`` for [-0.2, -0.05]; an integer is exact. The moments in the messages are
checked against numpy's eigenvalues of the matrix as written, lengths against numpy's norm, and the
poses of the loaded robots against pinocchio's (urdfdom 6 reads the same file).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.check import check_text

from conftest import ORACLE_TOL, pinocchio_poses, write

INERTIA_ATTRS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _body(inertia: dict[str, str], mass: str = "1") -> str:
    """A robot whose link 'arm' is a body (a box it collides with) with ``inertia`` (absent entries 0)."""
    entries = " ".join(f'{a}="{inertia.get(a, "0")}"' for a in INERTIA_ATTRS)
    return f"""<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="{mass}"/><inertia {entries}/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/></joint>
</robot>
"""


def _findings(text: str) -> dict[str, list[kinfk.Finding]]:
    found: dict[str, list[kinfk.Finding]] = {}
    for f in check_text(text, "robot.urdf"):
        found.setdefault(f.code, []).append(f)
    return found


def _moments(message: str) -> np.ndarray:
    """The principal moments a message lists, ``[a b c]``."""
    listed = re.search(r"\[([^\]]*)\]", message)
    assert listed, message
    return np.array([float(w) for w in listed.group(1).split()])


def _matrix(inertia: dict[str, str]) -> np.ndarray:
    v = {a: float(inertia.get(a, "0")) for a in INERTIA_ATTRS}
    return np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]], [v["ixz"], v["iyz"], v["izz"]]])


# --- inertia -------------------------------------------------------------------------------------

# Negative beyond the digits. Each: (entries, why no inertia the digits allow is positive semidefinite).
SURELY_NEGATIVE = {
    "ixx -0.1": (
        {"ixx": "-0.1", "iyy": "0.5", "izz": "0.5"},
        "ixx in [-0.2, -0.05] < 0; a diagonal entry is sum m(y^2+z^2) >= 0",
    ),
    "ixx -0.01": ({"ixx": "-0.01", "iyy": "0.5", "izz": "0.5"}, "ixx in [-0.02, -0.005] < 0"),
    "ixx -0.1, 1 1": ({"ixx": "-0.1", "iyy": "1", "izz": "1"}, "the issue's case: ixx in [-0.2, -0.05]"),
    "ixx -0.1, 1.0 1.0": ({"ixx": "-0.1", "iyy": "1.0", "izz": "1.0"}, "ixx in [-0.2, -0.05]"),
    "ixx -2e-3": ({"ixx": "-2e-3", "iyy": "1e-3", "izz": "1e-3"}, "no decimal point: exact, -0.002 < 0"),
    "ixy 1.5": ({"ixx": "1", "iyy": "1", "izz": "1", "ixy": "1.5"}, "ixx iyy exact 1, ixy >= 1.45: ixx iyy - ixy^2 < 0"),
    "ixy 1.02": (
        {"ixx": "1.00", "iyy": "1.00", "izz": "1.00", "ixy": "1.02"},
        "ixx, iyy <= 1.01, ixy >= 1.015: ixx iyy - ixy^2 <= 1.0201 - 1.030225 < 0",
    ),
}


@pytest.mark.parametrize("case", SURELY_NEGATIVE)
def test_a_moment_negative_beyond_its_digits_is_inertia_negative(case: str) -> None:
    inertia, _why = SURELY_NEGATIVE[case]
    found = _findings(_body(inertia))
    assert "inertia-not-positive-definite" not in found, found
    ((negative,),) = [found["inertia-negative"]]
    assert (negative.severity, negative.location.element) == ("error", "link 'arm'")
    expected = np.linalg.eigvalsh(_matrix(inertia))
    assert expected[0] < 0.0
    np.testing.assert_allclose(np.sort(_moments(negative.message)), expected, rtol=1e-5, atol=1e-12)


# Negative as written, but a positive semidefinite inertia prints so too: a zero moment (a warning on
# a body), not an impossible one. Each: (entries, the allowed positive semidefinite inertia).
EXPLAINED = {
    "-1.3e-20": ({"ixx": "-1.3e-20", "iyy": "1e-3", "izz": "1e-3"}, "exporters' zero: under the 1e-15 kg m^2 floor"),
    "-4e-17 off-diagonal": ({"ixx": "1e-3", "iyy": "1e-3", "izz": "0", "iyz": "4e-17"}, "izz iyy - iyz^2 = -1.6e-33: a zero"),
    "ixy 1.01": (
        {"ixx": "1.00", "iyy": "1.00", "izz": "1.00", "ixy": "1.01"},
        "'1.00' holds [0.995, 1.01], '1.01' [1.005, 1.02]: ixx = iyy = 1.0099, ixy = 1.005 is positive definite",
    ),
}


@pytest.mark.parametrize("case", EXPLAINED)
def test_a_moment_its_digits_explain_as_zero_is_no_inertia_negative(case: str) -> None:
    inertia, _why = EXPLAINED[case]
    found = _findings(_body(inertia))
    assert "inertia-negative" not in found, found
    ((warning,),) = [found["inertia-not-positive-definite"]]
    assert warning.severity == "warning"
    expected = np.linalg.eigvalsh(_matrix(inertia))
    assert expected[0] <= 0.0  # as written, not positive definite: numpy says so too
    np.testing.assert_allclose(np.sort(_moments(warning.message)), expected, rtol=1e-5, atol=1e-12)


def test_the_allowed_inertia_of_a_rounding_explained_case_is_positive_semidefinite() -> None:
    """Hand derivation of EXPLAINED['ixy 1.01']: '1.00' prints any value in [0.995, 1.01] (rounded
    or truncated to two decimals), '1.01' any in [1.005, 1.02]; ixx = iyy = 1.0099, ixy = 1.005
    prints as written and is positive definite, so the digits do not prove a negative moment."""
    allowed = np.array([[1.0099, 1.005, 0.0], [1.005, 1.0099, 0.0], [0.0, 0.0, 1.0]])
    assert f"{math.floor(1.0099 * 100) / 100:.2f}" == "1.00" and f"{1.005 + 1e-12:.2f}" == "1.01"
    assert np.linalg.eigvalsh(allowed).min() > 0.0


def test_a_negative_moment_on_a_frame_link_is_still_an_error() -> None:
    """The frame-link exemption (no geometry, mass <= 1e-6 kg) is for zero moments, not impossible ones."""
    text = _body({"ixx": "-0.1", "iyy": "1", "izz": "1"}, mass="0").replace(
        '<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>', ""
    )
    assert [f.severity for f in _findings(text)["inertia-negative"]] == ["error"]


# --- axes and quaternions --------------------------------------------------------------------------


def _revolute(axis: str, quat: str | None = None) -> str:
    """A revolute joint j with ``axis``; with ``quat``, a URDF 1.1 origin rotated by it."""
    version, origin = ("1.1", f'<origin xyz="0.1 0 0" quat_xyzw="{quat}"/>') if quat else ("1.0", '<origin xyz="0.1 0 0"/>')
    return f"""<?xml version="1.0"?>
<robot name="r" version="{version}">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    {origin}
    <axis xyz="{axis}"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""


# Axes that a unit vector prints as: each with the unit vector and how it is printed.
UNIT_AXES = {
    "0 0.707106 0.707106": "1/sqrt(2) = 0.70710678 truncated to six decimals (length 0.9999989)",
    "0.707107 0.707107 0": "1/sqrt(2) rounded to six decimals",
    "0 0 0.99999": "0.9999999 truncated to five decimals",
    "0 0 1.0000000000000002": "1 + 2**-52, as a double prints",
    "0.57735 0.57735 0.57735": "1/sqrt(3) = 0.5773503 rounded or truncated to five decimals",
    "0 0.7 0.7": "1/sqrt(2) rounded (or truncated) to one decimal: '0.7' stands for [0.65, 0.8]",
}
# Axes no unit vector prints as: each with the bound that excludes it.
NOT_UNIT_AXES = {
    "0 0.6 0.6": "each in [0.55, 0.7]: length <= 0.7 sqrt(2) = 0.98995",
    "0 0.7000 0.7000": "each in [0.69995, 0.7001]: length <= 0.99010",
    "0 0 1.00000001": "in [1.000000005, 1.00000002]: length >= 1 + 5e-9",
    "0 0 0.9998": "in [0.9997, 0.9999]",
    "1 1 0": "integers are exact: length sqrt(2)",
}


@pytest.mark.parametrize("axis", UNIT_AXES)
def test_an_axis_its_digits_explain_is_unit(axis: str, tmp_path: Path) -> None:
    text = _revolute(axis)
    found = _findings(text)
    assert "axis-not-unit" not in found, found["axis-not-unit"][0].message
    _same_pose_as_pinocchio(text, tmp_path)


@pytest.mark.parametrize("axis", NOT_UNIT_AXES)
def test_an_axis_no_unit_vector_prints_as_is_not_unit(axis: str, tmp_path: Path) -> None:
    text = _revolute(axis)
    ((warning,),) = [_findings(text)["axis-not-unit"]]
    assert warning.severity == "warning" and warning.location.element == "joint 'j'"
    length = float(re.search(r"has length ([0-9.e+-]+)", warning.message).group(1))  # type: ignore[union-attr]
    assert length == pytest.approx(np.linalg.norm([float(w) for w in axis.split()]), rel=1e-5)  # six significant digits
    _same_pose_as_pinocchio(text, tmp_path)  # normalised, as pinocchio (urdfdom 6) reads it


# Quaternions (x y z w, URDF 1.1): a rotation of 90 degrees about z is (0, 0, 1/sqrt(2), 1/sqrt(2)).
UNIT_QUATS = {
    "0 0 0.707106 0.707106": "truncated to six decimals",
    "0 0 0.7071068 0.7071068": "rounded to seven decimals",
    "0.5 0.5 0.5 0.5": "exact",
    "0 0 0.38268343 0.92387953": "45 degrees about z, rounded to eight decimals",
}
NOT_UNIT_QUATS = {
    "0 0 0.6 0.6": "each in [0.55, 0.7]: length <= 0.98995",
    "0 0 0.7070 0.7070": "each in [0.70695, 0.7071]: length <= 0.99999 < 1 - 1e-9",
    "0 0 1 1": "exact: length sqrt(2)",
}


@pytest.mark.parametrize("quat", UNIT_QUATS)
def test_a_quaternion_its_digits_explain_is_unit(quat: str, tmp_path: Path) -> None:
    text = _revolute("0 0 1", quat)
    found = _findings(text)
    assert "quat-not-unit" not in found, found["quat-not-unit"][0].message
    _same_pose_as_pinocchio(text, tmp_path)


@pytest.mark.parametrize("quat", NOT_UNIT_QUATS)
def test_a_quaternion_no_unit_one_prints_as_is_not_unit(quat: str, tmp_path: Path) -> None:
    text = _revolute("0 0 1", quat)
    ((warning,),) = [_findings(text)["quat-not-unit"]]
    assert warning.severity == "warning"
    length = float(re.search(r"has length ([0-9.e+-]+)", warning.message).group(1))  # type: ignore[union-attr]
    assert length == pytest.approx(np.linalg.norm([float(w) for w in quat.split()]), rel=1e-5)  # six significant digits
    _same_pose_as_pinocchio(text, tmp_path)


def test_the_unit_cases_hold_a_unit_vector_and_the_others_none() -> None:
    """The hand derivations above, checked: a unit vector prints as each UNIT case (rounding or
    truncating each component to the digits written), and for each NOT_UNIT case the box of values
    its digits allow lies wholly inside or outside the unit sphere (its nearest and furthest points)."""

    def box(word: str) -> tuple[float, float]:
        mantissa, _, exponent = word.partition("e")
        if "." not in mantissa:
            return float(word), float(word)
        unit = 10.0 ** (int(exponent or 0) - len(mantissa.partition(".")[2]))
        w = float(word)
        return (w - unit / 2, w + unit) if w > 0 else (w - unit, w + unit / 2) if w < 0 else (-unit, unit)

    for text in [*UNIT_AXES, *UNIT_QUATS]:
        boxes = [box(w) for w in text.split()]
        near = math.hypot(*(0.0 if lo <= 0 <= hi else min(abs(lo), abs(hi)) for lo, hi in boxes))
        far = math.hypot(*(max(abs(lo), abs(hi)) for lo, hi in boxes))
        assert near <= 1.0 + 1e-9 and far >= 1.0 - 1e-9, text
    for text in [*NOT_UNIT_AXES, *NOT_UNIT_QUATS]:
        boxes = [box(w) for w in text.split()]
        near = math.hypot(*(0.0 if lo <= 0 <= hi else min(abs(lo), abs(hi)) for lo, hi in boxes))
        far = math.hypot(*(max(abs(lo), abs(hi)) for lo, hi in boxes))
        assert near > 1.0 + 1e-9 or far < 1.0 - 1e-9, text


def _same_pose_as_pinocchio(text: str, tmp_path: Path) -> None:
    """kinfk loads the robot and poses 'arm' as pinocchio does (which normalises axis and quaternion)."""
    path = write(tmp_path / "robot.urdf", text)
    robot = kinfk.load(path)
    qs = np.array([[0.0], [0.7], [-2.1]])
    for q, theirs in zip(qs, pinocchio_poses(path, ("j",), ("arm",), qs), strict=True):
        np.testing.assert_allclose(robot.pose("arm", q), theirs["arm"], atol=ORACLE_TOL)
