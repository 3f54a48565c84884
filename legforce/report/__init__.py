"""Reports consume results: a stance's forces by every method (Markdown, JSON, CSV, plots), its
structural tables and moment diagrams, and a gait's files."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "Comparison": "legforce.report.stance",
    "compare_methods": "legforce.report.stance",
    "solution_document": "legforce.report.stance",
    "write_report": "legforce.report.stance",
    "moment_diagrams": "legforce.report.structure",
    "moments_figure": "legforce.report.structure",
    "utilisation_document": "legforce.report.structure",
    "utilisation_markdown": "legforce.report.structure",
    "gait_csv": "legforce.report.gait",
    "gait_figures": "legforce.report.gait",
    "write_gait_report": "legforce.report.gait",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
