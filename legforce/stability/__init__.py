"""Static stability of a stance: McGhee-Frank, longitudinal, energy and force-angle margins, and
the overturning about a support line (seed 001, eqs. 10-13)."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "Margin": "legforce.stability.margins",
    "StabilityReport": "legforce.stability.margins",
    "stability_margins": "legforce.stability.margins",
    "stance_stability": "legforce.stability.margins",
    "Overturn": "legforce.stability.overturning",
    "overturn": "legforce.stability.overturning",
    "tilt_history": "legforce.stability.overturning",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
