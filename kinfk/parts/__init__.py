"""The robot's drawn parts, backend-neutral: each ``<visual>`` (or ``<collision>``) as a shape or
triangles, its pose in the link and its colour (:mod:`.part`, built by :mod:`.build`; mesh files
read through trimesh by :mod:`.mesh_files`). The viewer (:mod:`kinfk.view`) turns them into meshcat
objects, :mod:`.export` into a ``trimesh.Scene`` (:meth:`kinfk.Robot.scene`, ``kinfk export``).
Importing this package loads neither trimesh nor meshcat: trimesh loads when a mesh is read or a
scene built.
"""

from .build import link_parts as link_parts
from .part import Part as Part
from .part import Shape as Shape
from .part import Triangles as Triangles
