"""Screenshots of a live meshcat scene in headless Chromium, for tests and trial reports.

Drake's meshcat page keeps a global ``viewer`` whose ``scene_tree`` mirrors the paths the server has set
(``/drake/illustration/gen3/...``); a path is taken as shown once it is in that tree and the number of loaded
objects has stopped changing (meshes decode asynchronously after their path appears).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.viz.chromium import ChromiumPage

# Every node path below the root of the page's scene tree, without creating any (SceneNode.find would).
SCENE_PATHS_JS = """(() => {
  if (typeof viewer === "undefined") return null;
  const paths = [];
  const walk = (node, prefix) => {
    for (const [name, child] of Object.entries(node.children)) {
      paths.push(prefix + "/" + name);
      walk(child, prefix + "/" + name);
    }
  };
  walk(viewer.scene_tree, "");
  return paths;
})()"""
NEXT_FRAMES_JS = "new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => done(true))))"
SETTLE_SECONDS = 0.5  # no new objects for this long: the scene has finished loading


def scene_paths(page: ChromiumPage) -> list[str]:
    """All paths in the page's meshcat scene tree (empty before the viewer exists)."""
    return page.evaluate(SCENE_PATHS_JS) or []


def wait_for_scene(page: ChromiumPage, paths: Sequence[str], timeout: float = 30.0) -> list[str]:
    """Wait until every one of ``paths`` is in the scene tree and loading has settled; return the tree."""
    wanted = [p.rstrip("/") for p in paths]
    has_all = f"(tree => {json.dumps(wanted)}.every(p => tree.has(p)))(new Set({SCENE_PATHS_JS} || []))"
    page.wait_for(has_all, timeout, f"meshcat paths {wanted} in the browser")
    deadline = time.monotonic() + timeout
    tree, stable_since = scene_paths(page), time.monotonic()
    while time.monotonic() - stable_since < SETTLE_SECONDS:
        if time.monotonic() > deadline:
            raise FgDrakeError(f"meshcat scene still loading after {timeout:.0f} s")
        time.sleep(0.1)
        now = scene_paths(page)
        if now != tree:
            tree, stable_since = now, time.monotonic()
    page.evaluate(NEXT_FRAMES_JS)
    return tree


def save_screenshot(
    url: str,
    out_png: str | Path,
    wait_for: Sequence[str] = ("/drake",),
    width: int = 1024,
    height: int = 768,
    timeout: float = 30.0,
) -> Path:
    """Open ``url`` (a meshcat page, e.g. ``meshcat.web_url()``) in headless Chromium, wait for the paths in
    ``wait_for`` to load, and write the view as a PNG to ``out_png``.
    """
    out_png = Path(out_png)
    with ChromiumPage(url, width, height, timeout=timeout) as page:
        wait_for_scene(page, wait_for, timeout)
        png = page.screenshot()
    out_png.parent.mkdir(parents=True, exist_ok=True)
    out_png.write_bytes(png)
    return out_png
