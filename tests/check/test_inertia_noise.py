"""Less inertia noise (issue 23 item 5): a frame link (no visual, no collision, mass <= 1e-6 kg)
has no ``inertia-not-positive-definite``, and a zero mass on a link shown but not colliding is
``mass-zero-visual`` (info), not ``mass-not-positive``.

Principal moments are derived by hand (a diagonal inertia's are its diagonal; the block
[[a, a], [a, a]] has 0 and 2a) and checked against the inertia pinocchio reads from the same text.
The negative moment on a frame link is tested in tests/check/test_number_digits.py.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.catalogue import RULES
from kinfk.check import check_text

from conftest import ORACLE_TOL, REPO, SEED, pinocchio_poses, write

# The link under test, "probe", sits on a revolute joint so that pinocchio keeps it a body of its
# own (a fixed joint would merge its inertia into its parent's).
TEMPLATE = """<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.3"/></geometry></collision>
  </link>
  <link name="probe">
    <inertial><mass value="{mass}"/><inertia {inertia}/></inertial>{geometry}
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="arm"/><child link="probe"/><origin xyz="0.2 0 0.1" rpy="0.4 -0.3 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""
# Inertias (attribute text) and their principal moments, ascending, by hand.
ZERO_MOMENT = ('ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="0"', (0.0, 1e-9, 1e-9))
OFF_DIAGONAL = ('ixx="1e-9" ixy="1e-9" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"', (0.0, 1e-9, 2e-9))
ALL_ZERO = ('ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"', (0.0, 0.0, 0.0))
POSITIVE = ('ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2.5e-4"', (1e-4, 2e-4, 2.5e-4))
VISUAL = '\n    <visual><geometry><sphere radius="0.01"/></geometry></visual>'
COLLISION = '\n    <collision><geometry><sphere radius="0.01"/></geometry></collision>'
PROBE = "link 'probe'"
MOMENT_TOL = 1e-20  # kg m^2: float error of a zero eigenvalue of entries near 1e-9 (and rtol 1e-12)


def robot(mass: str, inertia: tuple[str, tuple[float, ...]], geometry: str = "") -> str:
    return TEMPLATE.format(mass=mass, inertia=inertia[0], geometry=geometry)


def probe_findings(text: str) -> list[kinfk.Finding]:
    return [f for f in check_text(text) if f.location.element == PROBE]


def assert_pinocchio_reads(text: str, mass: str, moments: tuple[float, ...]) -> None:
    """pinocchio (urdfdom 6) reads the probe's mass and principal moments as derived by hand."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text)
    inertia = model.inertias[model.getJointId("j2")]
    assert inertia.mass == float(mass)
    np.testing.assert_allclose(np.linalg.eigvalsh(inertia.inertia), moments, rtol=1e-12, atol=MOMENT_TOL)


def reported_moments(finding: kinfk.Finding) -> list[float]:
    found = re.search(r"principal moments \[([^\]]*)\]", finding.message)
    assert found, finding.message
    return [float(v) for v in found.group(1).split()]


# --- 1. no inertia-not-positive-definite on a frame link ------------------------------------------
FRAME_MASSES = ("1e-6", "0.000001", "1e-7", "0")
FRAME_CASES = [(m, i) for m in FRAME_MASSES for i in (ZERO_MOMENT, OFF_DIAGONAL, ALL_ZERO) if (m, i) != ("0", ALL_ZERO)]


@pytest.mark.parametrize(("mass", "inertia"), FRAME_CASES, ids=[f"{m}-{i[1]}" for m, i in FRAME_CASES])
def test_a_frame_link_with_a_zero_moment_has_no_finding(mass: str, inertia: tuple[str, tuple[float, ...]]) -> None:
    text = robot(mass, inertia)
    assert_pinocchio_reads(text, mass, inertia[1])  # a zero moment there is: only the exemption is silent
    assert probe_findings(text) == []


NOT_FRAMES = [
    ("2e-6", ""),
    ("1e-3", ""),
    ("1.000001e-6", ""),  # just above the bound
    ("1e-7", COLLISION),
    ("1e-7", VISUAL),
    ("1e-7", VISUAL + COLLISION),
    ("1e-6", VISUAL),
]
NOT_FRAME_CASES = [(m, g, i) for m, g in NOT_FRAMES for i in (ZERO_MOMENT, OFF_DIAGONAL, ALL_ZERO)]


@pytest.mark.parametrize(
    ("mass", "geometry", "inertia"),
    NOT_FRAME_CASES,
    ids=[f"{m}-{'visual' * (VISUAL in g)}{'collision' * (COLLISION in g)}-{i[1]}" for m, g, i in NOT_FRAME_CASES],
)
def test_a_zero_moment_on_a_body_is_reported(mass: str, geometry: str, inertia: tuple[str, tuple[float, ...]]) -> None:
    text = robot(mass, inertia, geometry)
    assert_pinocchio_reads(text, mass, inertia[1])
    findings = probe_findings(text)
    assert [(f.code, f.severity) for f in findings] == [("inertia-not-positive-definite", "warning")]
    np.testing.assert_allclose(reported_moments(findings[0]), inertia[1], rtol=1e-5, atol=MOMENT_TOL)  # 6 digits printed


# --- 2. mass-zero-visual ---------------------------------------------------------------------------
@pytest.mark.parametrize("inertia", [POSITIVE, ALL_ZERO], ids=["positive", "all-zero"])
@pytest.mark.parametrize("mass", ["0", "0.0", "-0"])
def test_a_zero_mass_on_a_visual_only_link_is_mass_zero_visual(mass: str, inertia: tuple[str, tuple[float, ...]]) -> None:
    text = robot(mass, inertia, VISUAL + VISUAL)  # two visuals: a skin of parts
    assert_pinocchio_reads(text, "0", inertia[1])
    findings = probe_findings(text)
    assert [(f.code, f.severity, f.location.element) for f in findings] == [("mass-zero-visual", "info", PROBE)]
    assert "mass 0" in findings[0].message and findings[0].location.line == 8  # the <inertial> line, <mass> is on it


@pytest.mark.parametrize(
    "geometry", [COLLISION, VISUAL + COLLISION, COLLISION + VISUAL], ids=["collision", "both", "both-reversed"]
)
def test_a_zero_mass_on_a_colliding_link_stays_mass_not_positive(geometry: str) -> None:
    text = robot("0", POSITIVE, geometry)
    assert_pinocchio_reads(text, "0", POSITIVE[1])
    findings = probe_findings(text)
    # warning: the severity mass-not-positive had before issue 23 (catalogue at 39aafb2)
    assert [(f.code, f.severity, f.location.element) for f in findings] == [("mass-not-positive", "warning", PROBE)]


@pytest.mark.parametrize("inertia", [POSITIVE, ALL_ZERO], ids=["positive", "all-zero"])
def test_a_zero_mass_on_a_frame_link_is_no_finding(inertia: tuple[str, tuple[float, ...]]) -> None:
    assert probe_findings(robot("0", inertia)) == []


def test_a_tiny_positive_mass_on_a_visual_only_link_is_no_mass_finding() -> None:
    assert probe_findings(robot("1e-7", POSITIVE, VISUAL)) == []


def test_the_cli_reports_mass_zero_visual_as_info(tmp_path: Path) -> None:
    path = write(tmp_path / "skin.urdf", robot("0", POSITIVE, VISUAL))
    done = subprocess.run(
        [str(REPO / ".venv" / "bin" / "kinfk"), "check", "--format", "json", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr  # an info does not fail the check
    rows = [(r["code"], r["severity"], r["element"], r["line"]) for r in json.loads(done.stdout)]
    assert rows == [("mass-zero-visual", "info", PROBE, 8)]


def test_mass_zero_visual_is_in_the_catalogue_and_the_cli_rules() -> None:
    assert RULES["mass-zero-visual"].severity == "info"
    assert RULES["mass-not-positive"].severity == "warning"
    done = subprocess.run(
        [str(REPO / ".venv" / "bin" / "kinfk"), "check", "--rules"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert [line.split()[:2] for line in done.stdout.splitlines() if line.startswith("mass-zero-visual ")] == [
        ["mass-zero-visual", "info"]
    ]


def test_docs_rules_lists_mass_zero_visual() -> None:
    rows = [line for line in (REPO / "docs" / "rules.md").read_text().splitlines() if line.startswith("| `mass-zero-visual` |")]
    assert len(rows) == 1 and rows[0].split("|")[2].strip() == "info", rows


# --- 3. every case loads with pinocchio's poses -------------------------------------------------------
ALL_CASES = [robot(m, i) for m, i in FRAME_CASES] + [robot(m, i, g) for m, g, i in NOT_FRAME_CASES]
ALL_CASES += [robot(m, POSITIVE, g) for m in ("0", "1e-7") for g in ("", VISUAL, COLLISION, VISUAL + COLLISION)]


def test_every_case_loads_with_pinocchio_poses(tmp_path: Path) -> None:
    qs = np.random.default_rng(SEED).uniform(-3.0, 3.0, size=(2, 2))
    for k, text in enumerate(ALL_CASES):
        path = write(tmp_path / f"case{k}.urdf", text)
        loaded = kinfk.load(path)
        assert loaded.joint_names == ("j1", "j2")
        expected = loaded.fk(qs)
        for n, poses in enumerate(pinocchio_poses(path, loaded.joint_names, loaded.link_names, qs)):
            for link, T in poses.items():
                np.testing.assert_allclose(T, expected[link][n], rtol=0, atol=ORACLE_TOL, err_msg=f"case {k} {link}")
