"""What a stance can carry: the largest payload or push before the first limit (a foot that
slips or lifts, a motor at its torque limit), and the least friction it needs, by the
flexibility method's distribution (docs/capacity.md). The package is ``carry``:
``legforce.capacity`` is its function."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "Capacity": "legforce.carry.elastic",
    "LimitMargin": "legforce.carry.elastic",
    "capacity": "legforce.carry.elastic",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
