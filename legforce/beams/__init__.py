"""Structural results of the leg frames: sections from shapes, materials, and (per stance) the
internal forces and stresses of every segment and the deflections (issue 11)."""

from legforce.beams.materials import MATERIALS, Material, material
from legforce.beams.sections import Section, section_from_shape

__all__ = ["MATERIALS", "Material", "Section", "material", "section_from_shape"]
