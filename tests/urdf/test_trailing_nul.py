"""NUL bytes after ``</robot>`` are read as urdfdom reads them; every other XML error still refuses.

Simulator bundles end files with a NUL byte (pybullet_data's humanoid.urdf ends "</robot>\\r\\n\\0").
urdfdom reads a file's text up to its first NUL (TinyXML parses the C string), so check_urdf
(urdfdom 3) and pinocchio (urdfdom 6) load such a file; libxml2 refuses it. kinfk loads it with an
``xml-trailing-nul`` warning on the line of the first NUL. A NUL inside the document, anything but
whitespace among or after the padding NULs, and trailing text without a NUL stay ``xml-invalid``.
"""

from __future__ import annotations

import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import kinfk
from kinfk.check import check_file
from kinfk.cli import main

from conftest import CHECK_URDF_3, one_line

ROBOT = b"""<?xml version="1.0"?>
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0.1 0.2 0.3" rpy="0 0.5 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>
"""
LAST = ROBOT.count(b"\n") + 1  # the line after </robot>
# Refused by urdfdom 6 (pinocchio) and kinfk, read by urdfdom 3 (measured: check_urdf exits 0).
AFTER_ROOT = ("text after </robot>", "inside a trailing comment")
PADDED = {  # name -> (the file, the line of the first NUL, how many NULs)
    "one": (ROBOT + b"\x00", LAST, 1),
    "humanoid": (ROBOT.replace(b"\n", b"\r\n") + b"\x00", LAST, 1),  # CRLF, as pybullet_data writes it
    "several": (ROBOT + b"\x00" * 7, LAST, 7),
    "no newline": (ROBOT.rstrip() + b"\x00\x00", LAST - 1, 2),
    "spaced": (ROBOT + b"\x00\n \x00\t\x00\r\n", LAST, 3),
    "after a comment": (ROBOT + b"<!-- end -->\n\x00", LAST + 1, 1),
    "whitespace runs between": (ROBOT + b"\x00\x00 \r\n\t\x00\n\n\x00 ", LAST, 4),
    "after a UTF-8 BOM": (b"\xef\xbb\xbf" + ROBOT + b"\x00", LAST, 1),
}
# Other warnings of read_xml keep their place beside the padding's (urdfdom loads each of these).
WITH_OTHERS = {
    "version 1.1": (ROBOT.replace(b'version="1.0"', b'version="1.1"') + b"\x00", "xml-declaration"),
    "an undeclared prefix": (
        ROBOT.replace(b'<link name="a"/>', b'<link name="a" drake:x="1"/>') + b"\x00",
        "xml-namespace-undeclared",
    ),
    "a default namespace": (
        ROBOT.replace(b'<robot name="r">', b'<robot name="r" xmlns="urn:x">') + b"\x00",
        "xml-namespace-default",
    ),
}
REFUSED = {  # name -> (the file, the line xml-invalid names, words of its message)
    "inside an element": (ROBOT.replace(b'<link name="b"/>', b'<link name="b"/>\x00'), 4, "NUL byte (0x00) at column 19"),
    "inside a value": (ROBOT.replace(b'name="b"', b'name="b\x00"'), 4, "NUL byte"),
    "before the document": (b"\x00" + ROBOT, 1, "NUL byte"),
    "text after the NUL": (ROBOT + b"\x00garbage", LAST, "NUL byte (0x00) at column 1, after </robot>"),
    "an element after the NUL": (ROBOT + b"\x00<robot/>", LAST, "NUL byte"),
    "text after </robot>": (ROBOT + b"garbage", LAST, "Extra content at the end of the document"),
    "a truncated document": (ROBOT[: ROBOT.index(b"</joint>")] + b"\x00", 8, "NUL byte"),
    "inside a comment": (
        ROBOT.replace(b'<link name="b"/>', b'<link name="b"/><!-- x\x00y -->'),
        4,
        "NUL byte (0x00) at column 25",
    ),
    "inside a trailing comment": (ROBOT + b"<!-- a\x00 -->\n", LAST, "NUL byte (0x00) at column 7"),
    "inside CDATA": (ROBOT.replace(b'<link name="b"/>', b'<link name="b"><![CDATA[\x00]]></link>'), 4, "NUL byte"),
    "inside an attribute name": (ROBOT.replace(b'<link name="b"/>', b'<link na\x00me="b"/>'), 4, "NUL byte (0x00) at column 11"),
    "inside the end tag": (ROBOT.replace(b"</robot>", b"</robot\x00>"), LAST - 1, "NUL byte (0x00) at column 8"),
    "between the declaration and the root": (ROBOT.replace(b"?>\n", b"?>\n\x00\n"), 2, "NUL byte (0x00) at column 1"),
    "only NULs": (b"\x00" * 5, 1, "Document is empty"),
    "whitespace then NULs": (b"\n \x00\x00", 2, "NUL byte"),
    "a vertical tab after the NUL": (ROBOT + b"\x00\x0b\x00", LAST, "NUL byte (0x00) at column 1, after </robot>"),
    "a UTF-16 document padded with a UTF-16 NUL": (
        ROBOT.decode().replace('"1.0"?>', '"1.0" encoding="UTF-16"?>').encode("utf-16") + "\x00".encode("utf-16-le"),
        LAST,
        "Extra content at the end of the document",
    ),
    "UTF-16 without a BOM or a declaration": (ROBOT.split(b"\n", 1)[1].decode().encode("utf-16-be"), 1, "NUL byte"),
}
# Byte-for-byte the same robot in UTF-16, which libxml2 decodes: read as the UTF-8 file reads, or
# refused, never misread as text padded with NULs. (urdfdom 6 and 3 refuse these: TinyXML reads
# UTF-8 only.)
UTF16 = {
    "with a BOM": ROBOT.decode().replace('"1.0"?>', '"1.0" encoding="UTF-16"?>').encode("utf-16"),
    "with a BOM, no declaration": ROBOT.split(b"\n", 1)[1].decode().encode("utf-16"),
    "little-endian, declared": ROBOT.decode().replace('"1.0"?>', '"1.0" encoding="UTF-16"?>').encode("utf-16-le"),
}


def _write(tmp_path: pathlib.Path, data: bytes, name: str = "robot.urdf") -> pathlib.Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("name", PADDED)
def test_nul_padding_after_the_document_loads_with_a_warning(tmp_path: pathlib.Path, name: str) -> None:
    data, line, count = PADDED[name]
    path = _write(tmp_path, data)
    robot = kinfk.load(path)
    (found,) = robot.findings
    assert (found.code, found.severity, found.blocking) == ("xml-trailing-nul", "warning", False)
    assert found.location == kinfk.Location(str(path), line, "")
    assert f"{count} NUL byte{'s' if count > 1 else ''} (0x00) after the document" in str(found)
    clean = kinfk.load(_write(tmp_path, ROBOT, "clean.urdf"))
    q = np.array([[0.0], [0.7], [-1.9]])
    for link in clean.link_names:
        assert np.array_equal(robot.fk(q)[link], clean.fk(q)[link])
    assert [f.code for f in check_file(path)] == ["xml-trailing-nul"]
    assert kinfk.load(path, strict=True).findings == robot.findings  # a warning: strict refuses errors only


@pytest.mark.parametrize("name", REFUSED)
def test_every_other_nul_or_trailing_text_is_still_refused(
    tmp_path: pathlib.Path, name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    data, line, says = REFUSED[name]
    path = _write(tmp_path, data)
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    (found,) = info.value.findings
    assert (found.code, found.blocking, found.location.line) == ("xml-invalid", True, line)
    assert says in str(found)
    assert main(["pose", str(path)]) == 1
    assert one_line(capsys.readouterr().err)


def test_urdfdom_reads_up_to_the_first_nul(tmp_path: pathlib.Path) -> None:
    """The rule's reason, measured: pinocchio (urdfdom 6) and check_urdf (urdfdom 3) load the padded
    files and refuse a NUL inside the document; urdfdom 6 refuses text or an unclosed comment after </robot>, urdfdom 3 reads them. (Text after the NUL is
    never read by urdfdom, which loads that file too; kinfk refuses it, as libxml2 does.) Both
    refuse UTF-16 files, which TinyXML does not decode."""
    pin = pytest.importorskip("pinocchio")
    check_urdf = shutil.which(CHECK_URDF_3)

    def urdfdom(data: bytes) -> list[bool]:
        loads = []
        try:
            pin.buildModelFromUrdf(str(_write(tmp_path, data)))  # the bytes as they are (a BOM, UTF-16)
            loads.append(True)
        except ValueError:
            loads.append(False)
        if check_urdf is not None:
            run = subprocess.run([check_urdf, "/dev/stdin"], input=data, capture_output=True, timeout=60)
            loads.append(run.returncode == 0)
        return loads

    for name, (data, _, _) in PADDED.items():
        assert all(urdfdom(data)), name
    for name in REFUSED:
        if name not in ("text after the NUL", "an element after the NUL", "a vertical tab after the NUL", *AFTER_ROOT):
            assert not any(urdfdom(REFUSED[name][0])), name
    for name in AFTER_ROOT:  # urdfdom 6 refuses what follows the root element, urdfdom 3 reads it
        assert urdfdom(REFUSED[name][0]) == [False, True][: 1 + (check_urdf is not None)], name
    assert all(urdfdom(REFUSED["text after the NUL"][0]))
    assert all(urdfdom(REFUSED["a vertical tab after the NUL"][0]))  # not XML whitespace: kinfk refuses it
    for name, (data, _) in WITH_OTHERS.items():
        assert all(urdfdom(data)), name
    for name, data in UTF16.items():
        assert not any(urdfdom(data)), name


def test_check_and_the_command_line_warn_and_go_on(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, PADDED["several"][0])
    assert main(["check", str(path)]) == 0  # a warning: check passes unless --strict
    assert f"{path}:{LAST}: warning xml-trailing-nul 7 NUL bytes (0x00) after the document" in capsys.readouterr().out
    assert main(["check", "--strict", str(path)]) == 1
    capsys.readouterr()
    assert main(["pose", str(path), "-q", "j=0.5"]) == 0
    assert "Traceback" not in capsys.readouterr().err


def test_expand_copies_a_padded_urdf_as_it_is(tmp_path: pathlib.Path, capsysbinary: pytest.CaptureFixture[bytes]) -> None:
    """kinfk expand writes a URDF file as it is, so that kinfk.load(OUT) is kinfk.load(FILE)."""
    path = _write(tmp_path, PADDED["one"][0])
    out = tmp_path / "out.urdf"
    assert main(["expand", str(path), "-o", str(out)]) == 0
    assert out.read_bytes() == path.read_bytes()
    assert [f.code for f in kinfk.load(out).findings] == ["xml-trailing-nul"]


def test_a_xacro_file_padded_with_nul_is_refused_as_xacro_refuses_it(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """xacro reads with expat, which refuses any NUL ("not well-formed (invalid token)"): kinfk's
    expansion says so in one line, as for any file xacro cannot read."""
    path = _write(tmp_path, PADDED["one"][0], "robot.urdf.xacro")
    xacro = pytest.importorskip("xacro")
    with pytest.raises(Exception, match="invalid token"):
        xacro.process_file(str(path))
    assert [(f.code, f.location.line) for f in check_file(path)] == [("xacro-error", LAST)]
    assert main(["expand", str(path)]) == 1
    assert one_line(capsys.readouterr().err)


@pytest.mark.parametrize("name", WITH_OTHERS)
def test_other_xml_warnings_stay_beside_the_padding_s(tmp_path: pathlib.Path, name: str) -> None:
    data, code = WITH_OTHERS[name]
    robot = kinfk.load(_write(tmp_path, data))
    assert sorted(f.code for f in robot.findings) == sorted([code, "xml-trailing-nul"])
    clean = kinfk.load(_write(tmp_path, ROBOT, "clean.urdf"))
    for link in clean.link_names:
        assert np.array_equal(robot.fk([0.4])[link], clean.fk([0.4])[link])


@pytest.mark.parametrize("name", UTF16)
def test_a_utf16_file_is_read_as_its_utf8_twin_or_refused_never_misread(tmp_path: pathlib.Path, name: str) -> None:
    path = _write(tmp_path, UTF16[name])
    clean = kinfk.load(_write(tmp_path, ROBOT, "clean.urdf"))
    try:
        robot = kinfk.load(path)
    except kinfk.URDFSyntaxError as refused:
        assert [f.code for f in refused.findings] == ["xml-invalid"]
        return
    assert "xml-trailing-nul" not in [f.code for f in robot.findings]
    assert (robot.model.name, robot.link_names, robot.joint_names) == (clean.model.name, clean.link_names, clean.joint_names)
    q = np.array([[0.0], [0.7], [-1.9]])
    for link in clean.link_names:
        assert np.array_equal(robot.fk(q)[link], clean.fk(q)[link])


@pytest.mark.parametrize("expression", [r"'\x00'", r"'\0'", r"'a\u0000b'"], ids=["hex escape", "octal escape", "unicode escape"])
def test_a_nul_in_xacro_output_is_refused_in_one_line(
    tmp_path: pathlib.Path, expression: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """A xacro expression may evaluate to text with a NUL (xacro itself writes it into the name, as
    the assertion on xacro.process_file shows); the expanded document is then not XML: refused, on
    the expanded line, never read as padding."""
    path = _write(
        tmp_path,
        b'<?xml version="1.0"?>\n<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
        + f'  <xacro:property name="n" value="${{{expression}}}"/>\n'.encode()
        + b'  <link name="a${n}"/>\n</robot>\n',
        "robot.urdf.xacro",
    )
    xacro = pytest.importorskip("xacro")
    assert "\x00" in xacro.process_file(str(path)).getElementsByTagName("link")[0].getAttribute("name")
    (found,) = check_file(path)
    assert (found.code, found.blocking) == ("xml-invalid", True)
    assert "NUL byte (0x00)" in str(found)
    for command in (["expand"], ["tree"], ["pose"]):
        assert main([*command, str(path)]) == 1
        err = capsys.readouterr().err
        assert one_line(err) and "NUL byte" in err and "robot.urdf.xacro" in err, command
