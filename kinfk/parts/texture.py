"""A URDF ``<material>``'s ``<texture>`` as one colour: the image's mean, for a material that has
no ``<color>``.

The parts hold one colour per shape (:mod:`kinfk.parts.part`), so a texture is drawn as its mean
colour, the colour the viewer already gave a mesh file's texture where the mesh has no UVs
(:func:`kinfk.parts.mesh_files.image_mean_rgb` is that one computation); without it a dark grey
texture drew in the light default grey. The file is looked for as a mesh is (relative to the
robot file, ``package://``, ``file://``) and read only from the folders meshes may be read from.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from ..urdf import meshes
from ..urdf.packages import PackageSearch

# A texture is read whole to be averaged: a PNG of a few kilobytes can hold a huge image, so its
# size is checked from the header first (16.8 M pixels: 4096 x 4096, 64 MB decoded as RGBA).
MAX_TEXTURE_PIXELS = 4096 * 4096


def mean_rgb(
    filename: str, urdf_file: str, search: PackageSearch, access: meshes.MeshAccess | None
) -> tuple[float, float, float] | str:
    """The mean colour (each 0..1, from whole 0..255 steps) of the texture ``filename`` of a
    material in ``urdf_file``, or a one-line reason it cannot be had (refused, not found, not an
    image)."""
    resolution = meshes.resolve(filename, urdf_file, search, access)
    if resolution.refused:
        return f"is outside the folders kinfk reads meshes from ({meshes.TRUST_HINT})"
    if resolution.error:
        return f"cannot be looked for ({resolution.error})"
    if resolution.path is None:
        looked = ", ".join(resolution.looked) or f"no folder of package '{resolution.package}'; {resolution.searched}"
        return f"not found (looked at {looked})"
    try:
        stat, resolved = resolution.path.stat(), resolution.path.resolve()
    except (OSError, RuntimeError, ValueError) as err:  # RuntimeError: a symlink loop
        return f"cannot be read ({err})"
    return _cached_mean(str(resolved), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=64)
def _cached_mean(path: str, mtime_ns: int, size: int) -> tuple[float, float, float] | str:
    try:
        from PIL import Image, UnidentifiedImageError  # only for a robot with a texture
    except ImportError:
        return "not read: Pillow is not installed (pip install pillow)"
    from .mesh_files import image_mean_rgb

    try:
        with meshes.open_regular(Path(path)) as handle, Image.open(handle) as image:
            width, height = image.size  # from the header: nothing decoded yet
            if width * height > MAX_TEXTURE_PIXELS:
                return f"not read: {width} x {height} pixels, over the {MAX_TEXTURE_PIXELS:,} kinfk reads"
            image.load()
            mean = image_mean_rgb(image)
    except (OSError, UnidentifiedImageError, ValueError, Image.DecompressionBombError) as err:
        return f"is not an image kinfk can read ({str(err).splitlines()[0] if str(err) else type(err).__name__})"
    red, green, blue = (float(v) for v in np.round(mean) / 255.0)
    return red, green, blue
