"""Foundations every layer uses: errors, units and limits, descriptions and their validation,
files written atomically and the inputs a run read, progress, BLAS threads, text made safe for
every output format, the shipped data libraries."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "AnalysisError": "legforce.core.errors",
    "DescriptionError": "legforce.core.errors",
    "InfeasibleError": "legforce.core.errors",
    "InputError": "legforce.core.errors",
    "LegforceError": "legforce.core.errors",
    "LegforceWarning": "legforce.core.errors",
    "MechanismError": "legforce.core.errors",
    "PlacementError": "legforce.core.errors",
    "ReachError": "legforce.core.errors",
    "SingularFlexibilityError": "legforce.core.errors",
    "TerrainError": "legforce.core.errors",
    "TerrainInputError": "legforce.core.errors",
    "UnknownNameError": "legforce.core.errors",
    "finite_or_none": "legforce.core.io",
    "to_json": "legforce.core.io",
    "write_atomic": "legforce.core.io",
    "save_figure_atomic": "legforce.core.io",
    "load_yaml": "legforce.core.description",
    "validate": "legforce.core.description",
    "data_dir": "legforce.core.library",
    "list_shipped": "legforce.core.library",
    "list_library": "legforce.core.library",
    "resolve": "legforce.core.library",
    "Progress": "legforce.core.progress",
    "no_progress": "legforce.core.progress",
    "single_blas_thread": "legforce.core.threads",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
