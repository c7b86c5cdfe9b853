"""The saved Meshcat recording opens offline in headless Chromium with the arm and the object."""

import shutil

import pytest

from browser import static_html_scene_paths


@pytest.mark.skipif(shutil.which("chromium") is None and not __import__("os").path.exists("/usr/bin/chromium"), reason="needs Debian's chromium (apt-get install chromium)")
@pytest.mark.xdist_group("press_run")
def test_recording_shows_arm_and_object(press_run):
    out, _ = press_run
    html = out / "press.html"
    text = html.read_text()
    assert "http://" not in text.split("<script", 1)[0]  # nothing to fetch before the viewer
    paths = static_html_scene_paths(html)
    for body in ("upper_arm", "forearm"):
        assert any(p.endswith(f"/tsetserukou/{body}") for p in paths), paths
    assert any("sponge_block" in p for p in paths), paths
    assert any(p.startswith("/drake/contact_forces") for p in paths), paths
