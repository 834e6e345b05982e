"""kinfk check, rule by rule: one case file per rule, load and check agreeing, valid files accepted.

``tests/check_cases/CODE.urdf`` is a valid tiny robot with exactly one offending element, marked by
the XML comment ``HERE`` on the line the finding must report (the reader drops comments). Rules
that need bytes or a file system set up (a directory, a lowered size limit, an unreadable mesh)
are written by :func:`make_case` instead. ``docs/rules.md`` must list the catalogue as it is.
"""

from __future__ import annotations

import pathlib

import pytest

import kinfk
import kinfk.urdf.reader
import kinfk.urdf.safexml
from kinfk.catalogue import RULES
from kinfk.check import check_file, report
from kinfk.check.suppress import NOT_INLINE

from conftest import REPO, ROBOTS, erd_id, erd_urdfs

CASES = REPO / "tests" / "check_cases"
MESHES = CASES / "meshes"
VALID = CASES / "valid"
HERE = "<!-- HERE -->"
J = "joint 'j'"
B = "link 'b'"
# The element each case file's finding names; "" for document-level findings (no element yet).
ELEMENT = {
    "xml-invalid": "",
    "xml-doctype": "",
    "xml-declaration": "",
    "xml-namespace-undeclared": "",
    "xml-namespace-default": "",
    "xml-trailing-nul": "",
    "xacro-unexpanded": "<origin>",
    "root-not-robot": "<sdf>",
    "robot-name-missing": "<robot>",
    "robot-name-empty": "<robot>",
    "robot-version": "<robot>",
    "urdf-version-feature": "<robot>",
    "no-links": "robot 'r'",
    "link-duplicate": "link 'a'",
    "material-duplicate": "material 'grey'",
    "tree-cycle": "joint 'ab'",
    "tree-several-roots": "link 'c'",
    **dict.fromkeys(
        ["attribute-missing", "number-invalid", "vector-size", "number-not-finite", "joint-duplicate", "link-undefined"], J
    ),
    **dict.fromkeys(
        ["link-implicit-root", "joint-self", "link-two-parents", "joint-type-missing", "joint-type-unknown", "joint-floating"], J
    ),
    **dict.fromkeys(["limit-missing", "limit-inverted", "limit-negative", "axis-zero", "axis-not-unit", "joint-planar"], J),
    "dynamics-empty": J,
    **dict.fromkeys(["mimic-undefined", "mimic-cycle", "mimic-leader-type", "mimic-joint-type"], J),
    "number-separator": "<origin>",
    "number-too-long": J,
    **dict.fromkeys(["mimic-type-mismatch", "mimic-on-fixed", "mimic-portability", "joint-attribute-unknown"], J),
    **dict.fromkeys(["joint-element-unknown", "joint-element-duplicate", "origin-rpy-and-quat", "quat-zero", "quat-not-unit"], J),
    **dict.fromkeys(["joint-quat-ignored", "element-duplicate"], J),
    **dict.fromkeys(["attribute-unknown", "element-unknown"], B),
    **dict.fromkeys(["limit-bounds-missing"], J),
    **dict.fromkeys(["inertia-missing", "mass-missing", "mass-not-positive", "inertia-not-positive-definite"], B),
    **dict.fromkeys(["mass-negative", "inertia-negative", "geometry-zero", "mass-zero-visual"], B),
    **dict.fromkeys(["inertia-triangle", "geometry-missing", "geometry-unknown", "geometry-size", "mesh-missing"], B),
    **dict.fromkeys(["mesh-format", "mesh-outside", "mesh-uri-malformed", "package-unresolved", "material-undefined"], B),
    **dict.fromkeys(["suppression-invalid", "suppression-unused"], ""),  # about a comment, not an element
}
# need a file system set up (check-budget: a run's time budget): see make_case
INLINE = ("file-unreadable", "file-too-large", "check-budget", "mesh-unreadable", "xacro-error")
OPTIONS = {"check-budget": {"deadline": 0.0}}  # a run whose time budget ran out long ago (time.monotonic() > 0)
SUPPRESSION_CODES = ("suppression-invalid", "suppression-unused")
# mimic-joint-type needs a floating joint to exist
INFO_ALLOWED = ("joint-floating", "joint-planar", "mimic-joint-type", "suppression-unused", "mass-zero-visual")
ERD_ERRORS = {  # example-robot-data files that are broken upstream, and how
    "ur_description/urdf/ur3.urdf": {"robot-name-missing", "no-links"},  # an empty <robot/>
    "alex_description/urdf/alex_psyonic_hands.urdf": {"mimic-undefined"},  # fingers mimic 'index_q1' etc., not defined
    # Inertias with a negative principal moment (non-blocking: these load and pose): romeo's body
    # and hips (-0.021 kg m^2), tiago's antennas (-3.5e-8 with +3.5e-8 and +9.1e-8).
    "romeo_description/urdf/romeo_laas_small.urdf": {"inertia-negative"},
    **{f"tiago_description/robots/{n}.urdf": {"inertia-negative"} for n in ("tiago", "tiago_dual", "tiago_no_hand")},
}


def case_files() -> list[pathlib.Path]:
    return sorted(CASES.glob("*.urdf"))


def marked_line(text: str) -> int:
    (line,) = [n for n, text_line in enumerate(text.splitlines(), start=1) if HERE in text_line]
    return line


def make_case(code: str, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> tuple[pathlib.Path, int, str]:
    """The file for rule ``code``, the line its finding must report (0: none) and the element named."""
    if code == "file-unreadable":
        path = tmp_path / "robot.urdf"
        path.mkdir()  # a directory where a file was expected
        return path, 0, ""
    if code == "file-too-large":
        path = tmp_path / "robot.urdf"
        path.write_bytes((VALID / "unusual.urdf").read_bytes())
        for module in (kinfk.urdf.safexml, kinfk.urdf.reader):  # urdf.read_file checks the size before reading
            monkeypatch.setattr(module, "MAX_FILE_BYTES", 64)
        return path, 0, ""
    if code == "check-budget":
        path = tmp_path / "robot.urdf"
        path.write_bytes((VALID / "unusual.urdf").read_bytes())
        return path, 0, ""
    if code == "mesh-unreadable":
        path = tmp_path / "robot.urdf"
        text = (CASES / "mesh-missing.urdf").read_text().replace("meshes/nowhere.stl", "x.stl")
        path.write_text(text)
        (tmp_path / "x.stl").mkdir()  # exists, but is no file (as root, chmod 000 would not stop reading)
        return path, marked_line(text), B
    if code == "xacro-error":
        path = tmp_path / "robot.urdf.xacro"
        path.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">\n  <link name="${nope}"/>\n</robot>\n')
        return path, 0, ""  # xacro reports no line for an undefined property
    path = CASES / f"{code}.urdf"
    return path, marked_line(path.read_text()), ELEMENT[code]


def serious(findings: list[kinfk.Finding]) -> set[str]:
    return {f.code for f in findings if f.severity in ("error", "warning")}


# --- one case per rule ---------------------------------------------------------------------------
@pytest.mark.parametrize("code", list(RULES), ids=list(RULES))
def test_each_rule_is_reported_at_its_line_and_element(
    code: str, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path, line, element = make_case(code, tmp_path, monkeypatch)
    findings = check_file(path, **OPTIONS.get(code, {}))
    (found,) = [f for f in findings if f.code == code]
    assert (found.severity, found.location) == (RULES[code].severity, kinfk.Location(str(path), line, element))
    where = f"{path}:{line}" if line else str(path)
    assert str(found).startswith(f"{where}: {element}: " if element else f"{where}: ")
    assert report.line(found).startswith(f"{where}: {found.severity} {code}" + (f" {element}:" if element else ""))
    assert serious(findings) == ({code} if RULES[code].severity != "info" else set())
    if code not in INFO_ALLOWED:
        assert [f.code for f in findings if f.severity == "info"] == []


def test_every_rule_has_a_case_and_every_case_a_rule() -> None:
    files = {p.stem for p in case_files()}
    assert files.isdisjoint(INLINE)
    assert sorted(files | set(INLINE)) == sorted(RULES)
    assert set(ELEMENT) == files
    assert set(INFO_ALLOWED) <= set(RULES)


@pytest.mark.parametrize("path", case_files(), ids=lambda p: p.stem)
def test_each_case_file_marks_one_line(path: pathlib.Path) -> None:
    assert path.read_text().count(HERE) == 1


def test_a_missing_file_is_unreadable(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "nowhere.urdf"
    (found,) = check_file(path)
    assert (found.code, found.location, found.message) == ("file-unreadable", kinfk.Location(str(path), 0, ""), "no such file")
    with pytest.raises(kinfk.InputFileError, match="no such file"):
        kinfk.load(path)


def test_an_empty_file_is_not_xml(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "empty.urdf"
    path.write_bytes(b" \n\t\n")
    (found,) = check_file(path)
    assert (found.code, found.location.line, found.location.element) == ("xml-invalid", 0, "")
    assert str(found) == f"{path}: file is empty; expected a URDF <robot> document"


def test_billion_laughs_is_refused_at_its_doctype(tmp_path: pathlib.Path) -> None:
    entities = ['<!ENTITY lol0 "lol">'] + [f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10)]
    path = tmp_path / "laughs.urdf"
    path.write_text("\n".join(['<?xml version="1.0"?>', "<!DOCTYPE robot [", *entities, "]>", '<robot name="&lol9;"/>']))
    (found,) = check_file(path)
    assert (found.code, found.location.line) == ("xml-doctype", 2)


def test_an_unsupported_mesh_extension_is_a_format_finding(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text((CASES / "mesh-format.urdf").read_text().replace("meshes/not_a_mesh.stl", str(MESHES / "model.fbx")))
    (found,) = check_file(path, mesh_dirs=[MESHES])  # outside the robot's tree: a folder the user names
    assert (found.code, found.location.element) == ("mesh-format", B)
    assert "'.fbx' is not a mesh format" in found.message


def test_a_mesh_that_loads_is_not_reported(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text((CASES / "mesh-format.urdf").read_text().replace("meshes/not_a_mesh.stl", str(MESHES / "tri.stl")))
    assert check_file(path, mesh_dirs=[MESHES]) == []


def test_an_empty_mesh_is_unreadable(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text((CASES / "mesh-missing.urdf").read_text().replace("meshes/nowhere.stl", "empty.stl"))
    (tmp_path / "empty.stl").write_bytes(b"")
    assert [f.code for f in check_file(path)] == ["mesh-unreadable"]


def test_a_doctype_after_a_comment_naming_it_is_reported_at_its_own_line(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text(
        '<?xml version="1.0"?>\n<!-- no <!DOCTYPE here -->\n<!DOCTYPE robot>\n<robot name="r"><link name="a"/></robot>\n'
    )
    (found,) = check_file(path)
    assert (found.code, found.location.line) == ("xml-doctype", 3)


@pytest.mark.parametrize("xyz", ["1e308 1e308 0", "inf -inf 0"])
def test_extreme_numbers_are_findings_not_crashes(xyz: str, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text((CASES / "number-not-finite.urdf").read_text().replace("nan 0 0", xyz))
    findings = check_file(path)  # must not raise
    assert ("number-not-finite" in serious(findings)) == ("inf" in xyz)


# --- load and check are one truth ----------------------------------------------------------------
def assert_one_truth(path: pathlib.Path) -> list[kinfk.Finding]:
    """``kinfk.load`` refuses ``path`` exactly when check finds a blocking error, with every error
    and the first blocking one's text; otherwise the robot keeps check's findings of the file itself
    (all but the mesh files' and those about kinfk: comments, which only check reads). ``strict=True``
    refuses any error."""
    findings = check_file(path)
    errors = [f for f in findings if f.severity == "error"]
    blocking = [f for f in errors if f.blocking]
    if not blocking:
        robot = kinfk.load(path)
        check_only = ("mesh-missing", "mesh-unreadable", "mesh-format", "mesh-outside", "package-unresolved", *SUPPRESSION_CODES)
        assert list(robot.findings) == [f for f in findings if f.code not in check_only]
        if errors:
            with pytest.raises(kinfk.InvalidRobotError) as strict:
                kinfk.load(path, strict=True)
            assert sorted(map(str, strict.value.findings)) == sorted(map(str, errors))
        else:
            kinfk.load(path, strict=True)
        return findings
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.load(path)
    more = len(errors) - 1
    assert str(info.value) == str(blocking[0]) + (f" (and {more} more error{'s' if more > 1 else ''})" if more else "")
    assert sorted(map(str, info.value.findings)) == sorted(map(str, errors))
    return findings


@pytest.mark.parametrize("path", case_files(), ids=lambda p: p.stem)
def test_load_refuses_a_case_file_exactly_when_check_finds_a_blocking_error(path: pathlib.Path) -> None:
    findings = assert_one_truth(path)
    (found,) = [f for f in findings if f.code == path.stem]
    assert found.blocking == (RULES[path.stem].blocks != "no")  # each case puts its finding where it blocks, if it can


def test_a_kinematic_rule_blocks_only_in_the_kinematics(tmp_path: pathlib.Path) -> None:
    """The same unreadable number stops loading in a joint's origin, not in a visual's."""
    text = (CASES / "number-invalid.urdf").read_text()  # <origin xyz="0,0,1"> in joint 'j'
    visual = text.replace('<origin xyz="0,0,1" rpy="0 0 0"/>', "").replace(
        '<link name="b"/>',
        '<link name="b"><visual><origin xyz="0,0,1"/><geometry><sphere radius="1"/></geometry></visual></link>',
    )
    path = tmp_path / "visual.urdf"
    path.write_text(visual)
    (found,) = check_file(path)
    assert (found.code, found.severity, found.blocking, found.location.element) == ("number-invalid", "error", False, B)
    robot = kinfk.load(path)
    assert robot.link("b").visuals == ()  # the visual whose origin cannot be read is left out, and said so
    assert [f.code for f in robot.findings] == ["number-invalid"]
    with pytest.raises(kinfk.InvalidRobotError, match="is not a list of numbers"):
        kinfk.load(path, strict=True)
    assert [f.blocking for f in check_file(CASES / "number-invalid.urdf")] == [True]


def test_load_and_check_agree_on_a_too_large_file(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path, _, _ = make_case("file-too-large", tmp_path, monkeypatch)
    assert [f.code for f in assert_one_truth(path)] == ["file-too-large"]


def test_load_names_the_same_first_error_as_check(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    text = (CASES / "link-undefined.urdf").read_text()  # link-undefined on the joint at line 5
    path.write_text(text.replace("</robot>", '  <link name="d">\n    <inertial/>\n  </link>\n</robot>'))  # then mass-missing
    assert [f.code for f in check_file(path)] == ["link-undefined", "mass-missing", "inertia-missing"]
    assert_one_truth(path)


@pytest.mark.parametrize("path", sorted(ROBOTS.glob("*.urdf")), ids=lambda p: p.name)
def test_the_shipped_robots_are_clean(path: pathlib.Path) -> None:
    findings = assert_one_truth(path)
    expected = ["mimic-portability"] if path.name == "gripper.urdf" else []  # its thumb mimics a mimic, on purpose
    assert [f.code for f in findings if f.code != "joint-floating"] == expected


# --- valid but unusual ---------------------------------------------------------------------------
def test_valid_but_unusual_is_accepted() -> None:
    """A BOM, tabs, 1e-3, version="1.1", no <origin> or <axis>, no geometry, a capsule, a mirrored
    mesh, <gazebo>, <transmission>, <ros2_control> and comments."""
    path = VALID / "unusual.urdf"
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    assert check_file(path) == []
    assert assert_one_truth(path) == []
    assert kinfk.load(path).joint_names == ("shoulder",)


# --- example-robot-data --------------------------------------------------------------------------
@pytest.mark.parametrize("path", erd_urdfs(), ids=erd_id)
def test_example_robot_data_has_only_its_known_errors(path: pathlib.Path) -> None:
    findings = assert_one_truth(path)
    assert {f.code for f in findings if f.severity == "error"} == ERD_ERRORS.get(erd_id(path), set())
    assert [str(f) for f in findings if f.code == "package-unresolved"] == []


def test_the_known_broken_example_robot_data_files_exist() -> None:
    assert set(ERD_ERRORS) <= {erd_id(p) for p in erd_urdfs()}


# --- docs/rules.md -------------------------------------------------------------------------------
def test_docs_rules_lists_the_catalogue() -> None:
    text = (REPO / "docs" / "rules.md").read_text()
    table = text.split("<!-- table:start -->", 1)[1].split("<!-- table:end -->", 1)[0]
    rows = [[cell.strip() for cell in row.strip().strip("|").split("|")] for row in table.splitlines() if row.startswith("|")]
    header, separator, *body = rows
    assert header == ["code", "severity", "blocks loading", "title", "rationale", "inline comment"]
    assert all(cell and set(cell) <= set("-:") for cell in separator)
    listed = [(code.strip("`"), severity, blocks, inline.split(":")[0]) for code, severity, blocks, *_, inline in body]
    words = {"yes": "yes", "no": "no", "kinematic": "in the kinematics"}
    assert listed == [
        (rule.code, rule.severity, words[rule.blocks], "no" if rule.code in NOT_INLINE else "yes") for rule in RULES.values()
    ]
