"""Headless-Chromium helpers for inspecting Meshcat ``StaticHtml()`` recordings.

Not a test module: tests import it to check what a saved Meshcat page really
shows.  The page is opened in headless Chromium with a fresh temporary profile
and its own JavaScript is run; the three.js scene graph that the Meshcat viewer
builds is then read back.  WebGL is provided by SwiftShader (software), so no
GPU or display is needed.  Any attempt by the page to reach the network fails
(hostname resolution is disabled).
"""

import html
import json
import os
import pathlib
import re
import shlex
import shutil
import signal
import subprocess
import tempfile

CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"

_CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    # Software WebGL; without the opt-in, Chromium warns that the automatic
    # fallback is deprecated (and future versions may refuse WebGL outright).
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    # The page must never load anything from the internet.
    "--host-resolver-rules=MAP * ~NOTFOUND",
]

_RESULT_ID = "tactile-drake-scene-paths"

# Injected before the page's first <script>: records JavaScript errors and
# counts unsettled fetch() calls (the recording replays its commands, and
# three.js loads embedded meshes, via fetch of data: URLs).
_HOOKS = """
<script>
(function () {
  var t = window.__tactileDrake = {errors: [], pending: 0};
  window.addEventListener("error", function (e) { t.errors.push(String(e.message)); });
  window.addEventListener("unhandledrejection", function (e) { t.errors.push(String(e.reason)); });
  var realFetch = window.fetch;
  window.fetch = function () {
    t.pending++;
    var settle = function () { t.pending--; };
    var p = realFetch.apply(this, arguments);
    p.then(settle, settle);
    return p;
  };
})();
</script>
"""

# Injected at the end of <body>, after the viewer's own scripts.  Polls (in
# Chromium's virtual time) until all fetch() calls have settled and the scene
# graph has not changed for 1 s, then writes the Meshcat paths as JSON into a <pre>.
_PROBE = """
<script>
(function () {
  var t = window.__tactileDrake, errors = t.errors;
  function paths() {
    var v = window.viewer, out = [];
    if (!v || !v.scene) return null;
    v.scene.traverse(function (o) {
      var names = [];
      for (var n = o; n && n !== v.scene; n = n.parent) {
        if (!n.name) return;  // unnamed payload (Meshcat's "<object>") or helper
        names.unshift(n.name);
      }
      if (names.length) out.push("/" + names.join("/"));
    });
    return out;
  }
  var last = "", stableTicks = 0, ticks = 0;
  function finish(stable, list) {
    document.querySelectorAll("script").forEach(function (s) { s.remove(); });
    var el = document.createElement("pre");
    el.id = "%(id)s";
    el.textContent = JSON.stringify({stable: stable, paths: list, errors: errors});
    document.body.appendChild(el);
  }
  function poll() {
    ticks++;
    var list = null;
    try { list = paths(); } catch (e) { errors.push("probe: " + e); }
    var key = list ? list.join("\\n") : "";
    if (list && document.readyState === "complete" && t.pending === 0 && key === last) {
      stableTicks++;
    } else {
      stableTicks = 0;
    }
    last = key;
    if (stableTicks >= 10) return finish(true, list);
    if (ticks >= 200) return finish(false, list);
    setTimeout(poll, 100);
  }
  setTimeout(poll, 100);
})();
</script>
""" % {"id": _RESULT_ID}


def _run_chromium(args: list[str], timeout_s: float) -> str:
    """Run headless Chromium with the standard flags plus ``args``; return stdout.

    Uses a fresh temporary ``--user-data-dir``.  Raises RuntimeError with the
    tail of Chromium's stderr if it exits non-zero or exceeds ``timeout_s``
    (in which case its whole process group is killed).
    """
    with tempfile.TemporaryDirectory(prefix="chromium-profile-", ignore_cleanup_errors=True) as profile:
        cmd = [CHROMIUM, *_CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args]
        try:
            proc = subprocess.Popen(
                cmd,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )
        except OSError as e:
            raise RuntimeError(f"cannot start chromium ({CHROMIUM}): {e}") from e
        try:
            out, err = proc.communicate(timeout=timeout_s)
            problem = f"exited with code {proc.returncode}" if proc.returncode else None
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
            problem = f"timed out after {timeout_s:g} s"
    if problem:
        tail = "\n".join(err.decode(errors="replace").splitlines()[-30:])
        raise RuntimeError(f"chromium {problem}: {shlex.join(cmd)}\n--- stderr tail ---\n{tail}")
    return out.decode(errors="replace")


def static_html_scene_paths(html_path: pathlib.Path, timeout_s: float = 60.0) -> list[str]:
    """Return the Meshcat paths of the objects in a StaticHtml page's live scene.

    ``html_path`` is a file written from ``Meshcat.StaticHtml()``.  A copy with
    a small probe script appended is opened in headless Chromium; once the
    viewer's scene graph (``viewer.scene``) has stopped changing, every named
    three.js object is reported by the path of names from the scene root, e.g.
    ``/drake/visualizer/arm/forearm/arm/cyl`` (MultibodyPlant geometry is under
    ``/drake/visualizer/<model>/<body>/<model>/<geometry>``), plus the viewer's
    own nodes such as ``/Lights/SpotLight``, ``/Grid``, ``/Cameras/default``.
    Returned sorted and unique.

    Raises RuntimeError if Chromium fails or times out, or if the page never
    produced a settled scene (the page's JavaScript errors are included).
    """
    text = pathlib.Path(html_path).read_text(encoding="utf-8")
    cut = text.rfind("</body>")
    if cut < 0:
        cut = len(text)
    head = text.lower().find("<script")
    if not 0 <= head < cut:
        raise RuntimeError(f"{html_path} has no <script>; not a Meshcat StaticHtml page?")
    with tempfile.TemporaryDirectory(prefix="static-html-") as tmp:
        page = pathlib.Path(tmp) / "page.html"
        page.write_text(text[:head] + _HOOKS + text[head:cut] + _PROBE + text[cut:],
                        encoding="utf-8")
        dom = _run_chromium(
            # A tiny window keeps the software rendering of every frame cheap.
            ["--virtual-time-budget=30000", "--window-size=64,64", "--dump-dom",
             page.as_uri()],
            timeout_s)
    match = re.search(r'<pre id="%s">(.*?)</pre>' % _RESULT_ID, dom, re.DOTALL)
    if not match:
        raise RuntimeError(
            f"no scene result in the dumped DOM of {html_path} "
            f"(virtual time budget too small?); DOM head: {dom[:500]!r}")
    result = json.loads(html.unescape(match.group(1)))
    if not result["stable"] or result["paths"] is None:
        raise RuntimeError(
            f"Meshcat scene in {html_path} did not settle (viewer found: "
            f"{result['paths'] is not None}); page errors: {result['errors']}")
    return sorted(set(result["paths"]))


def static_html_screenshot(html_path: pathlib.Path, png_path: pathlib.Path,
                           size: tuple[int, int] = (800, 600),
                           timeout_s: float = 60.0) -> pathlib.Path:
    """Render a StaticHtml page headless and save a ``size`` (w, h) PNG screenshot.

    Meant for a person to look at (software-rendered WebGL, default camera).
    The shot is taken after 5 s of virtual time, when the recording's commands
    have been applied.  Returns ``png_path``.  Raises RuntimeError if Chromium
    fails, times out, or writes no PNG.
    """
    png_path = pathlib.Path(png_path).resolve()
    png_path.unlink(missing_ok=True)
    width, height = size
    _run_chromium(
        ["--virtual-time-budget=5000", f"--window-size={width},{height}",
         "--hide-scrollbars", f"--screenshot={png_path}",
         pathlib.Path(html_path).resolve().as_uri()],
        timeout_s)
    if not png_path.is_file() or png_path.stat().st_size == 0:
        raise RuntimeError(f"chromium wrote no screenshot to {png_path}")
    return png_path
