"""Structural design over many cases: leg sizing in every failure mode, and design envelopes
over foothold tolerances, friction, payload and dynamic factor."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "SizingOptions": "legforce.design.sizing",
    "SizingResult": "legforce.design.sizing",
    "SizingStance": "legforce.design.sizing",
    "size_robot": "legforce.design.sizing",
    "sized_document": "legforce.design.sizing",
    "DYNAMIC_FACTOR": "legforce.design.design_envelope",
    "Envelope": "legforce.design.design_envelope",
    "EnvelopeOptions": "legforce.design.design_envelope",
    "envelope": "legforce.design.design_envelope",
    "envelope_cases": "legforce.design.design_envelope",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
