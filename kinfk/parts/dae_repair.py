"""COLLADA files whose broken material drops their geometry: read again without that material.

pycollada (trimesh's COLLADA reader) drops an effect with a broken reference (a ``sampler2D``
whose ``source`` names no ``surface``: seen in example-robot-data's ANYmal foot), then the material
using it, then every ``instance_geometry`` binding that material: the triangles vanish with no
error and the link draws nothing. three.js and RViz draw such a file with the material missing.
Here the bindings to materials pycollada could not load are removed and the file read again, so
its triangles draw, in the colours of the materials that did load.
"""

from __future__ import annotations

import io
from typing import Any

import trimesh
from lxml import etree

_COLLADA = "{http://www.collada.org/2005/11/COLLADASchema}"


def lost_geometry(data: bytes, placed: int) -> bool:
    """Whether trimesh placed fewer meshes (``placed``) than the file instances geometries: one
    instance gives a mesh per triangle set, so fewer means some were dropped."""
    return placed < data.count(b"<instance_geometry")


def reload_without_broken_materials(data: bytes, resolver: Any) -> Any | None:
    """trimesh's scene of the COLLADA ``data`` with the bindings to unloadable materials removed,
    its textures read through ``resolver`` (a trimesh resolver); None when there are none."""
    import collada  # pycollada: trimesh's own COLLADA dependency

    errors = (collada.common.DaeError,)  # every pycollada error derives from it
    loaded_ids = {m.id for m in collada.Collada(io.BytesIO(data), ignore=list(errors)).materials}
    parser = etree.XMLParser(huge_tree=True, resolve_entities=False, no_network=True, load_dtd=False)
    root = etree.fromstring(data, parser)
    removed = 0
    for binding in list(root.iter(f"{_COLLADA}instance_material", "instance_material")):
        if binding.get("target", "").lstrip("#") not in loaded_ids:
            parent = binding.getparent()
            assert parent is not None
            parent.remove(binding)
            removed += 1
    if not removed:
        return None
    return trimesh.load(io.BytesIO(etree.tostring(root)), file_type="dae", resolver=resolver, process=False)
