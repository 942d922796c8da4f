"""The offline meshcat page: self-contained, written atomically, and rendered by a real browser.

The browser tests drive Debian's chromium (``apt-get install -y chromium``) with
Python playwright and software WebGL (SwiftShader through ANGLE). Without
chromium they are skipped on a developer's machine and fail under CI=true.
"""

from __future__ import annotations

import base64
import io
import os
import re
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import heubr_gait.reports.animation as animation
from heubr_gait.exceptions import InvalidConfiguration, InvalidParameter
from heubr_gait.reports.animation import AnimationTrack, find_remote_fetches, meshcat_viewer, write_animation_html

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--mute-audio",
]
VIEWPORT = {"width": 800, "height": 600}
BACKGROUND_RGB = np.array([255, 255, 255])
LEFT_BLUE_RGB = np.array([0.20, 0.40, 0.80]) * 255  # material left_blue of the URDF
RIGHT_ORANGE_RGB = np.array([0.90, 0.50, 0.15]) * 255  # material right_orange
ROBOT_PATH = ["meshcat", animation.SCENE_NODE, animation.ROBOT_NODE]


def synthetic_track(name: str = "synthetic", duration_s: float = 2.0, dt: float = 1e-3, stride_m: float = 0.5):
    """A walking-like motion: the hip moves forward, the legs swing in antiphase, the knees bend."""
    t = np.arange(0.0, duration_s, dt)
    w = 2.0 * np.pi / duration_s
    q = np.zeros((t.size, 11))
    q[:, 0] = stride_m * t / duration_s
    q[:, 1] = 1.03 + 0.02 * np.cos(2.0 * w * t)
    q[:, 3] = 0.35 * np.sin(w * t)  # left hip
    q[:, 7] = -0.35 * np.sin(w * t)  # right hip
    q[:, 4] = np.clip(0.3 + 0.25 * np.sin(w * t + 1.0), 0.0, 2.5)  # left knee
    q[:, 8] = np.clip(0.3 - 0.25 * np.sin(w * t + 1.0), 0.0, 2.5)  # right knee
    q[:, 5] = -(q[:, 3] + q[:, 4])  # ankles keep the feet level
    q[:, 9] = -(q[:, 7] + q[:, 8])
    single = np.sin(w * t) > 0.0
    support_min = np.where(single, q[:, 0] - 0.1, q[:, 0] - 0.3)
    support_max = np.where(single, q[:, 0] + 0.15, q[:, 0] + 0.3)
    zmp = q[:, 0] + 0.05 * np.sin(w * t)
    return AnimationTrack(name, t, q, zmp, support_min, support_max)


@pytest.fixture(scope="module")
def page_path(tmp_path_factory) -> Path:
    """The animation.html that ``compare_gaits`` writes for two planned cases (the real pipeline)."""
    from heubr_gait.cli.compare import main

    root = tmp_path_factory.mktemp("page")
    cases = root / "cases.toml"
    cases.write_text('["C_D0.5"]\ngait = "C"\n\n["A_D0.3"]\ngait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\n')
    assert main(["--cases", str(cases), "--out", str(root / "out"), "--dt", "0.005", "--no-figures", "--quiet"]) == 0
    return root / "out" / "animation.html"


# --- without a browser -------------------------------------------------------


def test_the_page_inlines_the_meshcat_bundle_and_fetches_nothing_remote(page_path):
    import meshcat

    html = page_path.read_text(encoding="utf-8")
    bundle = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
    assert bundle[:2000] in html and bundle[-2000:] in html
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.IGNORECASE)
    assert find_remote_fetches(html) == []
    # every scene command is a data: URL, never a fetch of a file or a server
    fetched = re.findall(r"fetch\(\s*\"([a-z]+):", html)
    assert fetched and set(fetched) == {"data"}


CASE_NAMES_JS = re.compile(r"var names = (\[.*?\]);")
CASE_STARTS_JS = re.compile(r"var starts = (\[.*?\]);")


def test_the_page_names_each_case_with_the_time_it_starts_playing(page_path):
    import json

    html = page_path.read_text(encoding="utf-8")
    assert html.count(f'id="{animation.CASE_LABEL_ID}"') == 1
    assert json.loads(CASE_NAMES_JS.search(html).group(1)) == ["C_D0.5", "A_D0.3"]
    # two cases of Tc = 2 s at 30 fps: the first is 60 frames and a hold of 15, so the second starts at 75 / 30 s
    assert json.loads(CASE_STARTS_JS.search(html).group(1)) == pytest.approx([0.0, 2.5])
    assert ">case 1 of 2: C_D0.5</div>" in html
    assert "<title>C_D0.5 - heubr_gait</title>" in html


def _scene_commands(html: str) -> list[bytes]:
    """The page's scene commands: the msgpack payloads of its ``data:`` URLs."""
    return [base64.b64decode(m) for m in re.findall(r'fetch\("data:[a-z/-]+;base64,([A-Za-z0-9+/=]+)"', html)]


def test_the_page_has_a_legend_of_its_markers_in_their_scene_colours_and_no_unlabelled_boxes(page_path):
    html = page_path.read_text(encoding="utf-8")
    assert html.count(f'id="{animation.LEGEND_ID}"') == 1
    legend = html.split(f'id="{animation.LEGEND_ID}"', 1)[1].split("</div>\n</div>", 1)[0]
    entries = dict(re.findall(r'data-marker="(\w+)"><span style="[^"]*background: (#[0-9a-f]{6});', legend))
    assert entries == {"support": "#2ca02c", "zmp": "#d62728"}
    assert entries == {"support": animation.css_colour(animation.SUPPORT_COLOR),
                       "zmp": animation.css_colour(animation.ZMP_COLOR)}  # fmt: skip
    assert "support interval" in legend and "ZMP (zero moment point)" in legend
    commands = _scene_commands(html)
    assert len(commands) > 10
    # the scene holds the robot, the support box and the ZMP ball, named in the legend, and nothing else
    nodes = {m.decode() for c in commands for m in re.findall(rb"/meshcat/walk/(\w+)", c)}
    assert nodes == {animation.ROBOT_NODE, animation.SUPPORT_NODE, animation.ZMP_NODE}, nodes


def test_case_start_times_follow_the_schedule_with_its_pauses():
    tracks = [synthetic_track("a", duration_s=1.0), synthetic_track("b", duration_s=0.5), synthetic_track("c")]
    # 10 frames of a (t <= 0.999 s) + a hold of 5, then 5 frames of b + 5
    assert animation.case_start_times(tracks, fps=10.0) == pytest.approx([0.0, 1.5, 2.5])
    assert animation.case_start_times(tracks, fps=10.0, pause_s=0.0) == pytest.approx([0.0, 1.0, 1.5])


def test_a_case_name_with_markup_cannot_break_out_of_the_label_script():
    import json

    name = '</script><img src=x onerror="alert(1)"><!--'
    page = animation._with_case_label("<html><head><title>MeshCat</title></head><body></body></html>", [name], [0.0])
    assert "</script><img" not in page and "<img" not in page and "<!--" not in page
    assert json.loads(CASE_NAMES_JS.search(page).group(1)) == [name]
    assert page.endswith("</body></html>")


def test_remote_fetch_detector_reports_remote_scripts_and_ignores_xml_namespaces():
    assert find_remote_fetches('<script src="https://cdn.example/three.js"></script>')
    assert find_remote_fetches('<link rel="stylesheet" href="//cdn.example/a.css">')
    assert find_remote_fetches('fetch("http://127.0.0.1:7000/scene")')
    assert find_remote_fetches('new WebSocket("ws://127.0.0.1:7000")')
    assert find_remote_fetches('document.createElementNS("http://www.w3.org/1999/xhtml","canvas")') == []
    assert find_remote_fetches('fetch("data:application/octet-binary;base64,AAAA")') == []


def test_page_leaves_no_temporary_file_and_is_readable_by_others(page_path):
    leftovers = [p.name for p in page_path.parent.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp"]
    assert leftovers == [".heubr_gait-compare-gaits.json"]  # the manifest of the outputs, nothing else
    assert "animation.html" in {p.name for p in page_path.parent.iterdir()}
    assert page_path.stat().st_mode & 0o044 == 0o044


def test_a_failed_write_keeps_the_old_page_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    out = tmp_path / "animation.html"
    out.write_text("old page", encoding="utf-8")
    monkeypatch.setattr(animation, "build_animation_html", lambda *a, **k: "<html>" + "x" * 100_000)

    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(animation.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space left"):
        write_animation_html(out, [synthetic_track(duration_s=0.1)])
    assert out.read_text(encoding="utf-8") == "old page"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["animation.html"]


def test_bad_arguments_raise_typed_errors_and_write_nothing(tmp_path):
    out = tmp_path / "animation.html"
    track = synthetic_track(duration_s=0.1)
    with pytest.raises(InvalidParameter, match="fps"):
        write_animation_html(out, [track], fps=0.0)
    with pytest.raises(InvalidParameter, match="tracks"):
        write_animation_html(out, [])
    with pytest.raises(InvalidParameter, match="must exist"):
        write_animation_html(tmp_path / "missing" / "animation.html", [track])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("q", np.zeros((5, 10)), r"q must have shape \(N, 11\)"),
        ("zmp_x", np.zeros(4), r"zmp_x must have shape \(5,\)"),
        ("t", np.array([0.0, 0.1, 0.1, 0.2, 0.3]), "t must increase strictly"),
        ("support_max_x", -np.ones(5), "support_max_x"),
        ("zmp_x", np.array([0.0, np.nan, 0.0, 0.0, 0.0]), "not finite"),
    ],
)
def test_track_rejects_inconsistent_arrays(field, value, message):
    fields = dict(
        name="bad",
        t=np.linspace(0.0, 0.4, 5),
        q=np.zeros((5, 11)),
        zmp_x=np.zeros(5),
        support_min_x=np.zeros(5),
        support_max_x=np.zeros(5),
    )
    fields[field] = value
    with pytest.raises(InvalidConfiguration, match=message):
        AnimationTrack(**fields)


def test_track_stores_read_only_copies():
    q = np.zeros((3, 11))
    track = AnimationTrack("c", np.array([0.0, 0.1, 0.2]), q, np.zeros(3), np.zeros(3), np.ones(3))
    q[0, 0] = 5.0
    assert track.q[0, 0] == 0.0
    with pytest.raises(ValueError):
        track.q[0, 0] = 1.0


def test_subsampling_to_fps_takes_the_last_sample_at_or_before_each_frame_time():
    track = synthetic_track(duration_s=2.0, dt=1e-3)
    indices = track.sample_indices(30.0)
    assert len(indices) == 60  # frames at 0, 1/30, ..., 59/30 <= 1.999 s
    frame_times = np.arange(60) / 30.0
    assert np.all(track.t[indices] <= frame_times + 1e-12)
    assert np.all(frame_times - track.t[indices] < 1e-3)


def test_the_meshcat_server_is_killed_even_when_the_block_raises():
    # Its start-up time (about 0.3 s here) is a speed figure, not a test: see the CLI's progress lines.
    with pytest.raises(RuntimeError, match="inside the block"):
        with meshcat_viewer() as viewer:
            proc = viewer.window.server_proc
            assert proc.poll() is None
            raise RuntimeError("inside the block")
    assert proc.poll() is not None, "the meshcat server is still running after the block"


# --- in a real browser -------------------------------------------------------


def _browser_or_skip():
    """Playwright's sync API, or skip (developer machine) / fail (CI=true) without chromium."""
    ci = os.environ.get("CI") == "true"
    why = None
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        why = f"chromium not installed at {CHROMIUM}: apt-get update && apt-get install -y chromium"
    else:
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            why = "playwright not installed: pip install -e '.[test]' (never run 'playwright install')"
    if why is not None:
        if ci:
            pytest.fail(why + " (required under CI=true)")
        pytest.skip(why)
    return sync_playwright


def _decode_png(data_url: str) -> np.ndarray:
    from PIL import Image

    assert data_url.startswith("data:image/png;base64,"), data_url[:40]
    image = Image.open(io.BytesIO(base64.b64decode(data_url.split(",", 1)[1]))).convert("RGB")
    return np.asarray(image).astype(int)


def _near(pixels: np.ndarray, rgb: np.ndarray, tol: float) -> np.ndarray:
    return np.linalg.norm(pixels - rgb, axis=-1) < tol


# One evaluate: render and read back before the frame is presented (the canvas
# has no preserveDrawingBuffer); also render once with the robot hidden, at the
# same animation time, to see which pixels are the robot's.
CAPTURE_JS = """
(robotPath) => {
  const robot = viewer.scene_tree.find(robotPath).object;
  viewer.render();
  const shown = viewer.renderer.domElement.toDataURL("image/png");
  robot.visible = false;
  viewer.render();
  const hidden = viewer.renderer.domElement.toDataURL("image/png");
  robot.visible = true;
  viewer.render();
  return {shown: shown, hidden: hidden, time: viewer.animator.time, playing: viewer.animator.playing};
}
"""

WEBGL_JS = """
() => {
  const canvases = Array.from(document.querySelectorAll("canvas"));
  const gl = viewer.renderer.getContext();
  return {
    n_canvases: canvases.length,
    is_renderer_canvas: canvases.includes(viewer.renderer.domElement),
    width: viewer.renderer.domElement.width,
    height: viewer.renderer.domElement.height,
    context: gl ? gl.constructor.name : null,
    lost: gl ? gl.isContextLost() : null,
    version: gl ? gl.getParameter(gl.VERSION) : null,
    n_actions: viewer.animator.actions.length,
    duration: viewer.animator.duration,
  };
}
"""

N_MESHES_JS = "() => { let n = 0; viewer.scene.traverse(o => { if (o.isMesh) n += 1; }); return n; }"
LABEL_JS = f"""
() => {{
  const label = document.getElementById("{animation.CASE_LABEL_ID}");
  const box = label.getBoundingClientRect();
  return {{text: label.textContent, index: label.getAttribute("data-case-index"), title: document.title,
           inside: box.left >= 0 && box.top >= 0 && box.right <= window.innerWidth && box.bottom <= window.innerHeight,
           visible: getComputedStyle(label).visibility === "visible" && box.width > 0 && box.height > 0}};
}}
"""
# The page's own controls (meshcat's "Animations" panel): its pause button, then its time slider, which sets
# the animator's clock and seeks every clip to it. Paused, nothing moves until the next seek.
PAUSE_JS = "() => { viewer.animator.pause(); return viewer.animator.playing; }"
SEEK_JS = "(time) => { viewer.animator.time_scrubber.setValue(time); }"
# The label is redrawn on the next animation frame: wait until the clock is at the time set (to the slider's
# rounding) and the label names the case that plays then.
LABEL_SHOWS_JS = f"""
([time, index]) => Math.abs(viewer.animator.time - time) < 1e-6
  && document.getElementById("{animation.CASE_LABEL_ID}").dataset.caseIndex === String(index)
"""
# Animation clock times [s] the test seeks to: two in the first case (Tc = 2 s), one in the second (from 2.5 s).
FIRST_S, LATER_S, SECOND_CASE_S = 0.5, 1.2, 3.0


@pytest.mark.browser
def test_page_renders_the_walking_robot_offline_in_headless_chromium(page_path):
    sync_playwright = _browser_or_skip()
    console_errors: list[str] = []
    page_errors: list[str] = []
    requests: list[str] = []
    start = time.perf_counter()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        try:
            context = browser.new_context(viewport=VIEWPORT, offline=True)
            page = context.new_page()
            page.set_default_timeout(60_000)  # every wait is for a condition; a loaded machine only makes it later
            page.on("console", lambda m: console_errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: page_errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto(page_path.as_uri(), wait_until="load")
            page.wait_for_function("typeof viewer !== 'undefined' && viewer.animator.actions.length > 0")
            # 11 box visuals + support box + ZMP sphere
            page.wait_for_function(f"({N_MESHES_JS})() >= 13")
            webgl = page.evaluate(WEBGL_JS)
            # It plays by itself: its clock moves on by more than 0.3 s of animation (or wraps round the loop).
            played_from = page.evaluate("() => [viewer.animator.playing, viewer.animator.time]")
            page.wait_for_function("(t0) => Math.abs(viewer.animator.time - t0) > 0.3", arg=played_from[1])
            still_playing = page.evaluate("() => viewer.animator.playing")
            # Then everything read is at a clock time the test sets, not at whatever time the machine reached.
            playing_after_pause = page.evaluate(PAUSE_JS)
            captures, labels = [], []
            for at_s, index in ((FIRST_S, 0), (LATER_S, 0), (SECOND_CASE_S, 1)):
                page.evaluate(SEEK_JS, at_s)
                page.wait_for_function(LABEL_SHOWS_JS, arg=[at_s, index])
                captures.append(page.evaluate(CAPTURE_JS, ROBOT_PATH))
                labels.append(page.evaluate(LABEL_JS))
        finally:
            browser.close()
    wall_s = time.perf_counter() - start
    first, second, _ = captures
    label_first, label_later, label_second = labels

    # A WebGL canvas with a live context, sized to the window.
    assert webgl["n_canvases"] >= 1 and webgl["is_renderer_canvas"], webgl
    assert webgl["context"] in ("WebGLRenderingContext", "WebGL2RenderingContext"), webgl
    assert webgl["lost"] is False and webgl["version"].startswith("WebGL"), webgl
    assert (webgl["width"], webgl["height"]) == (VIEWPORT["width"], VIEWPORT["height"]), webgl
    # One clip per animated node: 11 visuals, support, ZMP.
    # two cases of Tc = 2 s, each followed by a 0.5 s hold
    assert webgl["n_actions"] >= 13 and webgl["duration"] == pytest.approx(2 * (2.0 + 0.5), abs=0.1), webgl

    shown, hidden, later = (_decode_png(first["shown"]), _decode_png(first["hidden"]), _decode_png(second["shown"]))
    n_pixels = shown.shape[0] * shown.shape[1]
    not_background = np.abs(shown - BACKGROUND_RGB).max(axis=-1) > 8
    robot = np.abs(shown - hidden).max(axis=-1) > 8
    blue = _near(shown, LEFT_BLUE_RGB, 60.0)
    orange = _near(shown, RIGHT_ORANGE_RGB, 60.0)
    moved = np.abs(later - shown).max(axis=-1) > 8
    print(
        f"\nbrowser test wall time {wall_s:.2f} s; {webgl['context']} {webgl['version']}; "
        f"of {n_pixels} pixels: not background {not_background.mean():.2%}, robot {robot.mean():.2%}, "
        f"left blue {blue.mean():.2%}, right orange {orange.mean():.2%}, "
        f"changed from {first['time']:.2f} s to {second['time']:.2f} s of animation {moved.mean():.2%}"
    )
    assert not_background.mean() > 0.005, "the canvas is (nearly) blank"
    assert robot.mean() > 0.005, "hiding the robot changes (nearly) no pixel: the robot is not drawn"
    assert blue.mean() > 0.001 and orange.mean() > 0.001, "the URDF link colours are not on the canvas"

    # The animation plays by itself until paused; paused, each capture is at the time the slider set.
    assert played_from[0] and still_playing, (played_from, still_playing)
    assert playing_after_pause is False
    # (the slider rounds to its step of 1 ms)
    assert [c["time"] for c in captures] == pytest.approx([FIRST_S, LATER_S, SECOND_CASE_S], abs=1e-6)
    assert not any(c["playing"] for c in captures), [c["playing"] for c in captures]
    assert moved.mean() > 0.001, f"the poses at {FIRST_S} s and {LATER_S} s are drawn identically: nothing animates"

    # The label names the case playing, on the page and in its title, and moves on with the clock.
    assert label_first["visible"] and label_first["inside"], label_first
    assert (label_first["text"], label_first["index"]) == ("case 1 of 2: C_D0.5", "0"), label_first
    assert label_first["title"] == "C_D0.5 - heubr_gait", label_first
    assert label_later["text"] == "case 1 of 2: C_D0.5", label_later
    assert (label_second["text"], label_second["index"]) == ("case 2 of 2: A_D0.3", "1"), label_second
    assert label_second["title"] == "A_D0.3 - heubr_gait", label_second

    assert page_errors == [], page_errors
    assert console_errors == [], console_errors
    remote = [u for u in requests if not u.startswith(("file:", "data:", "blob:"))]
    assert remote == [], remote


@pytest.mark.parametrize("ci, outcome", [("true", pytest.fail.Exception), ("", pytest.skip.Exception)])
def test_missing_chromium_skips_on_a_developer_machine_and_fails_under_ci(ci, outcome, monkeypatch, tmp_path):
    monkeypatch.setattr(sys.modules[__name__], "CHROMIUM", tmp_path / "no-chromium")
    monkeypatch.setenv("CI", ci)
    with pytest.raises(outcome, match="chromium not installed"):
        _browser_or_skip()


LEGEND_JS = f"""
() => {{
  const legend = document.getElementById("{animation.LEGEND_ID}");
  const box = legend.getBoundingClientRect();
  const label = document.getElementById("{animation.CASE_LABEL_ID}").getBoundingClientRect();
  return {{text: legend.textContent,
           inside: box.left >= 0 && box.top >= 0 && box.right <= window.innerWidth && box.bottom <= window.innerHeight,
           visible: getComputedStyle(legend).visibility === "visible" && box.width > 0 && box.height > 0,
           overlaps_label: !(box.right < label.left || label.right < box.left || box.bottom < label.top ||
                             label.bottom < box.top)}};
}}
"""


@pytest.mark.browser
def test_the_pages_legend_is_shown_inside_the_window_clear_of_the_case_label(page_path):
    sync_playwright = _browser_or_skip()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        try:
            page = browser.new_context(viewport=VIEWPORT, offline=True).new_page()
            page.set_default_timeout(60_000)  # a wait for a condition; a loaded machine only makes it later
            page.goto(page_path.as_uri(), wait_until="load")
            page.wait_for_function(f"document.getElementById('{animation.LEGEND_ID}') !== null")
            legend = page.evaluate(LEGEND_JS)  # nothing in it moves with the animation's clock
        finally:
            browser.close()
    assert legend["visible"] and legend["inside"] and not legend["overlaps_label"], legend
    assert "support interval" in legend["text"] and "ZMP (zero moment point)" in legend["text"], legend
