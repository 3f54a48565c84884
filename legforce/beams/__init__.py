"""The legs as a frame of beams: the stance's leg structure (segments, stiffnesses, axes), and
given its foot forces the internal forces and stresses, deflections, utilisation, every failure
mode and the frame's linear eigenvalue buckling."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "LegStructure": "legforce.beams.structure",
    "Segment": "legforce.beams.structure",
    "StanceStructure": "legforce.beams.structure",
    "TerrainCompliance": "legforce.beams.structure",
    "build_structure": "legforce.beams.structure",
    "StanceInternalForces": "legforce.beams.internal",
    "internal_forces": "legforce.beams.internal",
    "SegmentUtilisation": "legforce.beams.utilisation",
    "worst_segment": "legforce.beams.utilisation",
    "worst_utilisation": "legforce.beams.utilisation",
    "MIN_WALL_M": "legforce.beams.modes",
    "MODES": "legforce.beams.modes",
    "NOT_CHECKED": "legforce.beams.modes",
    "StanceModes": "legforce.beams.stance_modes",
    "FrameBuckling": "legforce.beams.frame_buckling",
    "load_point": "legforce.beams.frame_buckling",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
