"""The interactive 3-D scene of a stance or a gait (``legforce view``): a self-contained HTML
page rendered by three.js. :mod:`legforce.view.scene` builds the scene's data,
:mod:`legforce.view.terrain_patch` the terrain's triangles, :mod:`legforce.view.html` the page."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "FrameInput": "legforce.view.scene",
    "build_scene": "legforce.view.scene",
    "frame_input_of_instant": "legforce.view.scene",
    "frame_input_of_solution": "legforce.view.scene",
    "page_html": "legforce.view.html",
    "scene_json": "legforce.view.html",
    "write_scene_html": "legforce.view.html",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
