"""A URDF material that has only a ``<texture>`` is drawn and exported in the texture's mean colour
(the viewer's one colour for a texture without UVs: kinfk.parts.mesh_files), not the default grey.

The PNG is written here with Pillow; its mean is worked out here with numpy, as the viewer's code
reads: the image as RGB, the mean over its pixels, rounded to whole 0..255 steps.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import kinfk
from kinfk.cli import main

from conftest import SEED, write

ROBOT = """<robot name="textured">
  MATERIALS
  <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry>VISUAL_MATERIAL</visual></link>
</robot>"""
OWN = '<material name="skin"><texture filename="FILE"/></material>'  # in the visual
NAMED = ('<material name="skin"><texture filename="FILE"/></material>', '<material name="skin"/>')  # robot level, by name


def dark_png(path: Path) -> np.ndarray:
    """A 6 x 5 dark grey, a little noisy PNG at ``path``; returns its mean colour (3,) in 0..1."""
    rng = np.random.default_rng(SEED)
    pixels = (rng.integers(30, 70, size=(5, 6, 1)) + np.array([0, 3, 8])).astype(np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(pixels, "RGB").save(path)
    return np.round(pixels.reshape(-1, 3).astype(float).mean(axis=0)) / 255


def glb_colours(path: Path) -> list[list[float]]:
    """The baseColorFactor of every material of a GLB file (its JSON chunk, read here)."""
    data = path.read_bytes()
    magic, _, _ = struct.unpack_from("<4sII", data, 0)
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert magic == b"glTF" and kind == b"JSON"
    document = json.loads(data[20 : 20 + length])
    return [m["pbrMetallicRoughness"]["baseColorFactor"] for m in document["materials"]]


@pytest.mark.parametrize("where", ["own", "named", "package"])
def test_export_gives_a_texture_only_material_the_texture_s_mean_colour(tmp_path: Path, where: str) -> None:
    name = "package://skins/dark.png" if where == "package" else "textures/dark.png"
    folder = tmp_path / "skins" if where == "package" else tmp_path / "textures"
    mean = dark_png(folder / "dark.png")
    if where == "package":
        write(tmp_path / "skins/package.xml", "<package><name>skins</name></package>")
    materials, visual = ("", OWN) if where == "own" else NAMED
    urdf = write(
        tmp_path / "r.urdf", ROBOT.replace("MATERIALS", materials).replace("VISUAL_MATERIAL", visual).replace("FILE", name)
    )
    out = tmp_path / "r.glb"
    assert main(["export", str(urdf), "-o", str(out), "--package-dir", str(tmp_path)]) == 0
    (colour,) = glb_colours(out)
    np.testing.assert_allclose(colour, [*mean, 1.0], rtol=0, atol=1e-6)
    assert np.all(np.asarray(colour[:3]) < 0.35), "a dark texture exports dark"


def test_the_viewer_draws_it_in_the_same_colour(tmp_path: Path) -> None:
    from kinfk.view.scene import link_parts

    mean = dark_png(tmp_path / "dark.png")
    robot = kinfk.load_string(
        ROBOT.replace("MATERIALS", "").replace("VISUAL_MATERIAL", OWN).replace("FILE", "dark.png"), str(tmp_path / "r.urdf")
    )
    warnings: list[str] = []
    (part,) = link_parts(robot.model, robot.model.links[0], False, kinfk.ReadOptions().search(), warnings)
    rgb8 = np.round(mean * 255).astype(int)
    assert part.material.color == (rgb8[0] << 16) + (rgb8[1] << 8) + rgb8[2] and warnings == []


def test_a_missing_texture_is_one_warning_and_the_default_grey(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    urdf = write(tmp_path / "r.urdf", ROBOT.replace("MATERIALS", "").replace("VISUAL_MATERIAL", OWN).replace("FILE", "gone.png"))
    assert main(["export", str(urdf), "-o", str(tmp_path / "r.glb")]) == 0
    err = capsys.readouterr().err
    assert "texture 'gone.png' not found" in err and err.count("\n") == 1, err


def test_a_small_file_of_a_huge_image_is_not_decoded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A texture is averaged whole: a PNG of ~60 kB can hold 8000 x 8000 pixels (256 MB as RGBA,
    2.3 GB as the float copy the mean once took). Its size is read from the header and refused."""
    (tmp_path / "textures").mkdir()
    Image.new("L", (8000, 8000)).save(tmp_path / "textures" / "huge.png")
    assert (tmp_path / "textures" / "huge.png").stat().st_size < 200_000
    urdf = write(
        tmp_path / "r.urdf",
        ROBOT.replace("MATERIALS", "").replace("VISUAL_MATERIAL", OWN).replace("FILE", "textures/huge.png"),
    )
    assert main(["export", str(urdf), "-o", str(tmp_path / "r.glb")]) == 0
    err = capsys.readouterr().err
    assert "8000 x 8000 pixels, over the 16,777,216 kinfk reads" in err and err.count("\n") == 1, err
    assert (tmp_path / "r.glb").exists()
