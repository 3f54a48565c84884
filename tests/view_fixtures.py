"""A URDF robot with visuals for the 3-D view's tests: the shipped minipod with primitive
visuals (boxes, a cylinder, a sphere, one coloured) added to four links."""

from __future__ import annotations

import shutil
from pathlib import Path
from xml.etree import ElementTree

from legforce.core.library import data_dir

#: visuals added: link -> (geometry element, origin xyz, origin rpy, rgba or None)
VISUALS = {
    "base": (
        '<box size="0.30 0.16 0.05"/>',
        (0.01, 0.0, 0.02),
        (0.0, 0.0, 0.1),
        (0.1, 0.75, 0.2, 1.0),
    ),
    "FL_thigh": (
        '<cylinder radius="0.012" length="0.09"/>',
        (0.0, 0.0, -0.045),
        (0.3, 0.0, 0.0),
        None,
    ),
    "HR_shank": ('<box size="0.02 0.03 0.10"/>', (0.0, 0.01, -0.05), (0.0, 0.2, -0.4), None),
    "FR_foot": ('<sphere radius="0.015"/>', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None),
}


def dress_minipod(folder: Path) -> Path:
    """Write the dressed minipod (URDF and sidecar) into ``folder``; returns the sidecar."""
    robots = data_dir("robots")
    tree = ElementTree.parse(robots / "minipod.urdf")
    links = {link.get("name"): link for link in tree.getroot().findall("link")}
    for name, (geometry, xyz, rpy, rgba) in VISUALS.items():
        visual = ElementTree.SubElement(links[name], "visual")
        ElementTree.SubElement(
            visual, "origin", xyz=" ".join(map(str, xyz)), rpy=" ".join(map(str, rpy))
        )
        holder = ElementTree.SubElement(visual, "geometry")
        holder.append(ElementTree.fromstring(geometry))
        if rgba is not None:
            material = ElementTree.SubElement(visual, "material", name=f"{name}_colour")
            ElementTree.SubElement(material, "color", rgba=" ".join(map(str, rgba)))
    tree.write(folder / "minipod.urdf")
    shutil.copy(robots / "minipod.yaml", folder / "minipod.yaml")
    return folder / "minipod.yaml"


def meshed_minipod(folder: Path, scale: str = "1 1 1", vertex: float | None = None) -> Path:
    """The shipped minipod with one mesh visual on its base: a 10 x 5 x 2 cm box written as
    ``part.stl`` (its first vertex's x set to ``vertex`` when given, as an exporter that
    overflowed would write it) at the URDF ``<mesh scale>``; returns the sidecar."""
    import numpy as np
    import trimesh

    box = trimesh.creation.box(extents=(0.10, 0.05, 0.02))
    vertices = np.array(box.vertices)
    if vertex is not None:
        vertices[0, 0] = vertex
    with np.errstate(invalid="ignore"):  # the exporter's face normals of a non-finite vertex
        trimesh.Trimesh(vertices, box.faces, process=False).export(folder / "part.stl")
    robots = data_dir("robots")
    tree = ElementTree.parse(robots / "minipod.urdf")
    base = next(link for link in tree.getroot().findall("link") if link.get("name") == "base")
    geometry = ElementTree.SubElement(ElementTree.SubElement(base, "visual"), "geometry")
    ElementTree.SubElement(geometry, "mesh", filename="part.stl", scale=scale)
    tree.write(folder / "minipod.urdf")
    shutil.copy(robots / "minipod.yaml", folder / "minipod.yaml")
    return folder / "minipod.yaml"
