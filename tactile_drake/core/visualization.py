"""Meshcat: the arm and objects live while a run goes on, contact forces, a standalone recording."""

from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

from tactile_drake.base.files import write_atomically


def add_meshcat(builder, plant, scene_graph, meshcat: Meshcat):
    """Draws the illustration geometry and the contact forces (red arrows, 10 N per metre)."""
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1 / 32)
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    ContactVisualizer.AddToBuilder(
        builder, plant, meshcat, ContactVisualizerParams(newtons_per_meter=10.0)
    )
    meshcat.SetCameraPose([0.9, -0.9, 0.1], [0.1, 0.0, -0.3])
    # The grid lies at z = 0, the shoulder's height; the arm works below it, so it only gets in
    # the way.
    meshcat.SetProperty("/Grid", "visible", False)
    return visualizer


def save_static_html(meshcat: Meshcat, path) -> Path:
    """Writes the recorded animation as one HTML file that opens with no network."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    html = meshcat.StaticHtml().encode()
    return write_atomically(path, lambda f: f.write(html))
