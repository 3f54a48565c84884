"""The interactive 3-D scene of a stance or a gait (``legforce view``): a self-contained HTML
page rendered by three.js. :mod:`legforce.view.scene` builds the scene's data,
:mod:`legforce.view.terrain_patch` the terrain's triangles, :mod:`legforce.view.html` the page."""

from legforce.view.html import page_html, scene_json, write_scene_html
from legforce.view.scene import (
    FrameInput,
    build_scene,
    frame_input_of_instant,
    frame_input_of_solution,
)

__all__ = [
    "FrameInput",
    "build_scene",
    "frame_input_of_instant",
    "frame_input_of_solution",
    "page_html",
    "scene_json",
    "write_scene_html",
]
