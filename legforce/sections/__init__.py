"""Cross-sections and materials: tube, bar and rectangular shapes and their constants, the
shipped materials, tube catalogues, and sections estimated from a link's mass and inertia."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "Section": "legforce.sections.shapes",
    "rect": "legforce.sections.shapes",
    "rect_tube": "legforce.sections.shapes",
    "round_bar": "legforce.sections.shapes",
    "section_from_shape": "legforce.sections.shapes",
    "tube": "legforce.sections.shapes",
    "MATERIALS": "legforce.sections.materials",
    "Material": "legforce.sections.materials",
    "material": "legforce.sections.materials",
    "SHIPPED_CATALOGUES": "legforce.sections.catalogue",
    "TubeSize": "legforce.sections.catalogue",
    "load_catalogue": "legforce.sections.catalogue",
    "EstimatedTube": "legforce.sections.estimate",
    "estimate_tube": "legforce.sections.estimate",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
