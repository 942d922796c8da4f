"""One self-contained meshcat page that plays the walking cases one after another.

Each case is an :class:`AnimationTrack` (the robot's configuration, the ZMP x [m] and the support
interval [m] over one cycle). :func:`write_animation_html` records, in a local meshcat server, the
robot (the URDF's box visuals), a flat box on the floor over the support interval and a sphere at the
ZMP, sets a side camera, and writes ``viewer.static_html()``: the JS bundle is inlined and every scene
command is a ``data:`` URL, so the page opens from disk with no server and no network.

The cases play in the order given, each followed by a short pause on its last pose. A label over the
top left corner of the page names the case playing (``case k of n: NAME``; also the page's title): a
small inline script reads the animation's clock every frame. A legend over the bottom left corner names
the markers: the support interval (green) and the ZMP (red ball). World frame as in
``docs/conventions.md``: x forward, z up, the sagittal plane y = 0.
"""

from __future__ import annotations

import contextlib
import html as html_text
import io
import json
import logging
import math
import os
import re
import time
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.exceptions import HeubrGaitError, InvalidConfiguration, InvalidParameter, TooMuchWork, value_or_type
from heubr_gait.io.files import write_atomic
from heubr_gait.robots import as_robot

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

logger = logging.getLogger(__name__)

NQ = 11
"""Configuration size of the planar-base model: (base_x, base_z, base_pitch, 8 joints)."""

SCENE_NODE = "walk"
"""Parent of everything animated, shifted so the camera sees the walk (see ``_add_static_scene``)."""
ROBOT_NODE = "heubr1"
SUPPORT_NODE = "support_interval"
ZMP_NODE = "zmp"

SUPPORT_THICKNESS_M = 0.004
SUPPORT_DEPTH_M = 0.4
"""Extent of the support box along y [m]: it covers both feet (y = +-0.1 m) and the ZMP sphere."""
MIN_SUPPORT_WIDTH_M = 1e-3
"""A support interval of zero length is drawn this wide, so the box never degenerates [m]."""
ZMP_RADIUS_M = 0.03
ZMP_Y_M = -0.17
"""The ZMP sphere sits on the camera's side of the feet so that a foot never hides it [m]."""

SUPPORT_COLOR = 0x2CA02C
ZMP_COLOR = 0xD62728
BACKGROUND_RGB = (1.0, 1.0, 1.0)
"""Uniform background (top and bottom of meshcat's gradient alike), RGB in [0, 1]."""

CAMERA_TARGET_Z_M = 0.75
"""The camera aims at this height above the floor, over the middle of the walk [m]."""
CAMERA_HEIGHT_ABOVE_TARGET_M = 0.3
MIN_ASPECT = 4.0 / 3.0
"""The whole walk fits a window at least this wide for its height."""
CAMERA_VERTICAL_FOV_RAD = math.radians(75.0)
"""meshcat's default perspective camera."""

PAUSE_BETWEEN_CASES_S = 0.5

CASE_LABEL_ID = "heubr-case-label"
"""``id`` of the page's element that names the case playing."""
LEGEND_ID = "heubr-legend"
"""``id`` of the page's legend of the markers (support interval, ZMP)."""

_LEGEND_HTML = """
<div id="{legend_id}" style="position: fixed; bottom: 8px; left: 8px; z-index: 10; padding: 4px 10px;
 font: 14px/1.5 sans-serif; color: #222; background: rgba(255, 255, 255, 0.85); border: 1px solid #bbb;
 border-radius: 4px; pointer-events: none;">
<div data-marker="support"><span style="display: inline-block; width: 22px; height: 8px; margin-right: 6px;
 vertical-align: middle; background: {support};"></span>support interval (the feet's points on the ground)</div>
<div data-marker="zmp"><span style="display: inline-block; width: 12px; height: 12px; margin: 0 11px 0 5px;
 vertical-align: middle; border-radius: 50%; background: {zmp};"></span>ZMP (zero moment point)</div>
<div style="color: #555;">left leg blue, right leg orange; side view, x forward</div>
</div>
"""

_CASE_LABEL_HTML = """
<div id="{label_id}" data-case-index="0" style="position: fixed; top: 8px; left: 8px; z-index: 10;
 padding: 4px 10px; font: 16px/1.3 sans-serif; color: #222; background: rgba(255, 255, 255, 0.85);
 border: 1px solid #bbb; border-radius: 4px; pointer-events: none;">{first}</div>
<script>
(function () {{
  // Names the case playing: case k runs from starts[k] [s] of the animation's clock to starts[k + 1].
  var names = {names};
  var starts = {starts};
  var label = document.getElementById("{label_id}");
  var shown = -1;
  function caseAt(time) {{
    var k = 0;
    while (k + 1 < starts.length && starts[k + 1] <= time + 1e-9) {{ k += 1; }}
    return k;
  }}
  function update() {{
    var time = (typeof viewer !== "undefined" && viewer.animator) ? viewer.animator.time : 0;
    var k = caseAt(time);
    if (k !== shown) {{
      shown = k;
      label.textContent = "case " + (k + 1) + " of " + names.length + ": " + names[k];
      label.setAttribute("data-case-index", String(k));
      document.title = names[k] + " - heubr_gait";
    }}
    window.requestAnimationFrame(update);
  }}
  update();
}})();
</script>
"""

_REMOTE_PATTERNS: tuple[re.Pattern[str], ...] = tuple(
    re.compile(p, re.IGNORECASE)
    for p in (
        r"<(?:script|link|img|iframe|source|video|audio|embed|object)\b[^>]*?\b(?:src|href|data)\s*=\s*[\"']?\s*(?:https?:)?//",
        r"\bfetch\s*\(\s*[\"'`]\s*(?:https?:)?//",
        r"\burl\s*\(\s*[\"']?\s*(?:https?:)?//",
        r"@import\s+[\"']?\s*(?:https?:)?//",
        r"\bimport\s*\(\s*[\"'`]\s*(?:https?:)?//",
        r"\bnew\s+(?:WebSocket|EventSource|Worker)\s*\(\s*[\"'`]\s*(?:wss?:|https?:)?//",
    )
)


@dataclass(frozen=True)
class AnimationTrack:
    """One walking case to animate, sampled at increasing times.

    Attributes:
        name: the case's name, e.g. ``"A_D0.3"``.
        t: sample times [s], shape (N,), strictly increasing.
        q: configurations, shape (N, 11): ``(base_x [m], base_z [m], base_pitch [rad],
            8 joints [rad])`` in the order of :func:`heubr_gait.robots.model.coordinate_names`.
        zmp_x: ZMP [m], shape (N,).
        support_min_x: rear end of the support interval [m], shape (N,).
        support_max_x: front end of the support interval [m], shape (N,), >= ``support_min_x``.
        robot: the name of the robot whose motion it is (``result.robot.name``), or ``""`` (no robot said):
            :func:`write_animation_html` refuses a track of another robot than the one it draws.

    The arrays are copied and stored read-only.
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    zmp_x: np.ndarray
    support_min_x: np.ndarray
    support_max_x: np.ndarray
    robot: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidParameter("name", self.name, "must be a non-empty string")
        if not isinstance(self.robot, str):
            raise InvalidParameter("robot", self.robot, "must be a robot's name (a str) or ''")
        arrays: dict[str, np.ndarray] = {}
        for field_name in ("t", "q", "zmp_x", "support_min_x", "support_max_x"):
            try:
                value = np.array(getattr(self, field_name), dtype=float)
            except (TypeError, ValueError) as e:
                raise InvalidConfiguration(f"track {self.name!r}: {field_name} is not a numeric array ({e})") from e
            arrays[field_name] = value
        n = arrays["t"].shape[0] if arrays["t"].ndim == 1 else -1
        if n < 1:
            raise InvalidConfiguration(
                f"track {self.name!r}: t must have shape (N,) with N >= 1, got {arrays['t'].shape}"
            )
        if arrays["q"].shape != (n, NQ):
            raise InvalidConfiguration(
                f"track {self.name!r}: q must have shape (N, {NQ}) = ({n}, {NQ}), got {arrays['q'].shape}"
            )
        for field_name in ("zmp_x", "support_min_x", "support_max_x"):
            if arrays[field_name].shape != (n,):
                raise InvalidConfiguration(
                    f"track {self.name!r}: {field_name} must have shape ({n},) like t, got {arrays[field_name].shape}"
                )
        for field_name, value in arrays.items():
            if not np.all(np.isfinite(value)):
                bad = np.argwhere(~np.isfinite(value))[0].tolist()
                raise InvalidConfiguration(f"track {self.name!r}: {field_name}{bad} is not finite")
        if n > 1 and not np.all(np.diff(arrays["t"]) > 0):
            i = int(np.argmax(~(np.diff(arrays["t"]) > 0)))
            raise InvalidConfiguration(
                f"track {self.name!r}: t must increase strictly; t[{i}] = {arrays['t'][i]} "
                f">= t[{i + 1}] = {arrays['t'][i + 1]}"
            )
        reversed_ = arrays["support_max_x"] < arrays["support_min_x"]
        if np.any(reversed_):
            i = int(np.argmax(reversed_))
            raise InvalidConfiguration(
                f"track {self.name!r}: support_max_x[{i}] = {arrays['support_max_x'][i]} < "
                f"support_min_x[{i}] = {arrays['support_min_x'][i]}"
            )
        for field_name, value in arrays.items():
            value.setflags(write=False)
            object.__setattr__(self, field_name, value)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0])

    def sample_indices(self, fps: float) -> np.ndarray:
        """Indices of the samples shown at ``fps`` frames per second.

        Frame k shows the last sample at or before ``t[0] + k / fps``, for every
        such time up to ``t[-1]``: the data are subsampled, not interpolated, so
        a jump of the support interval stays a jump.
        """
        _check_fps(fps)
        n_frames = int(math.floor(self.duration_s * fps + 1e-9)) + 1
        times = self.t[0] + np.arange(n_frames) / fps
        return np.clip(np.searchsorted(self.t, times + 1e-12, side="right") - 1, 0, len(self.t) - 1)


MAX_ANIMATION_FRAMES = 20_000
"""Most frames of one animation page, the pauses included (about 2 kB of HTML and 15 kB of memory each)."""


def animation_frames(durations_s: Sequence[float], fps: float, pause_s: float = PAUSE_BETWEEN_CASES_S) -> int:
    """The frames of a page playing tracks of these durations [s] at ``fps``, each held ``pause_s`` [s] at its end."""
    _check_fps(fps)
    hold = max(0, round(pause_s * fps))
    return sum(int(math.floor(d * fps + 1e-9)) + 1 + hold for d in durations_s)


def check_animation_frames(
    durations_s: Sequence[float], fps: float, pause_s: float = PAUSE_BETWEEN_CASES_S, field: str = "--fps"
) -> int:
    """The frame count of :func:`animation_frames`, or :class:`TooMuchWork` above :data:`MAX_ANIMATION_FRAMES`.

    Called before any case is computed: the page's size is bounded before the work.
    """
    n = animation_frames(durations_s, fps, pause_s)
    if n > MAX_ANIMATION_FRAMES:
        raise TooMuchWork(
            field,
            fps,
            f"the animation would have {n} frames (cases x cycle time x fps, with the pauses) > {MAX_ANIMATION_FRAMES}",
            fix="lower --fps, use fewer or shorter cases, or add --no-animation",
        )
    return n


def _check_fps(fps: float) -> None:
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and 1.0 <= fps <= 240.0):
        raise InvalidParameter("fps", fps, "must be a number in [1, 240] frames per second")


def find_remote_fetches(html: str) -> list[str]:
    """Snippets of ``html`` that would fetch something over the network.

    Looks for script/link/img/... ``src``/``href`` attributes, ``fetch``,
    CSS ``url()``/``@import``, dynamic ``import()`` and sockets whose address is
    ``http(s)://`` or protocol-relative ``//``. XML namespace strings such as
    ``"http://www.w3.org/1999/xhtml"`` (in three.js) fetch nothing and are not reported.
    """
    hits: list[str] = []
    for pattern in _REMOTE_PATTERNS:
        for m in pattern.finditer(html):
            hits.append(html[m.start() : min(len(html), m.end() + 60)])
    return hits


@contextlib.contextmanager
def meshcat_viewer() -> Iterator[Any]:
    """A ``meshcat.Visualizer`` with its own server subprocess, killed on exit.

    No browser is opened. The server is killed (and its pipes and the ZMQ
    socket closed) when the block ends, normally or by an exception; meshcat
    also registers an ``atexit`` kill of its own.

    Raises:
        HeubrGaitError: the meshcat server could not be started.
    """
    with warnings.catch_warnings():
        # meshcat 0.3.2 imports zmq.eventloop.ioloop, deprecated since pyzmq 17.
        warnings.simplefilter("ignore", DeprecationWarning)
        # at call time: meshcat is loaded only where meshcat_viewer runs
        import meshcat

    start = time.perf_counter()
    try:
        # meshcat prints the server's URL on stdout; nobody is meant to open it.
        with contextlib.redirect_stdout(io.StringIO()):
            viewer = meshcat.Visualizer()
    except (RuntimeError, OSError) as e:
        raise HeubrGaitError(
            f"cannot start the meshcat server ({e}); check that meshcat, pyzmq and tornado are installed "
            "(pip install 'meshcat>=0.3.2,<0.4') and that local TCP ports 6000-7100 can be bound"
        ) from e
    logger.debug("meshcat server started in %.3f s", time.perf_counter() - start)
    try:
        yield viewer
    finally:
        _shutdown(viewer)


def _shutdown(viewer: Any) -> None:
    window = viewer.window
    socket = getattr(window, "zmq_socket", None)
    if socket is not None:
        socket.close(linger=0)
    proc = getattr(window, "server_proc", None)
    if proc is None:
        return
    if proc.poll() is None:
        proc.kill()
    try:
        proc.wait(timeout=10)
    finally:
        for pipe in (proc.stdout, proc.stderr):
            if pipe is not None:
                pipe.close()


@dataclass(frozen=True)
class _Frame:
    """One key of the animation: the meshcat frame number and what it shows."""

    number: float
    case_index: int
    q: np.ndarray
    zmp_x: float
    support_min_x: float
    support_max_x: float


def _schedule(tracks: Sequence[AnimationTrack], fps: float, pause_s: float) -> list[_Frame]:
    """Keys of the whole animation: case after case, each held ``pause_s`` on its last pose."""
    hold = max(0, round(pause_s * fps))
    frames: list[_Frame] = []
    number = 0.0
    for k, track in enumerate(tracks):
        indices = track.sample_indices(fps)
        for i in indices:
            frames.append(
                _Frame(
                    number,
                    k,
                    track.q[i],
                    float(track.zmp_x[i]),
                    float(track.support_min_x[i]),
                    float(track.support_max_x[i]),
                )
            )
            number += 1.0
        if hold:
            last = frames[-1]
            number += hold - 1
            frames.append(_Frame(number, k, last.q, last.zmp_x, last.support_min_x, last.support_max_x))
            number += 1.0
    return frames


def case_start_times(
    tracks: Sequence[AnimationTrack], fps: float, pause_s: float = PAUSE_BETWEEN_CASES_S
) -> list[float]:
    """The animation clock [s] at which each track starts playing on the page."""
    starts: list[float] = []
    seen = -1
    for frame in _schedule(tracks, fps, pause_s):
        if frame.case_index != seen:
            seen = frame.case_index
            starts.append(frame.number / fps)
    return starts


def _script_json(value: Any) -> str:
    """``value`` as JSON that is safe inside an HTML ``<script>`` (no ``</`` or ``<!--`` can close it)."""
    return json.dumps(value, ensure_ascii=True).replace("<", "\\u003c").replace(">", "\\u003e")


def css_colour(rgb: int) -> str:
    """``0x2CA02C`` as CSS ``"#2ca02c"``."""
    return f"#{rgb:06x}"


def _with_case_label(page: str, names: Sequence[str], starts: Sequence[float]) -> str:
    """``page`` with the element and script that name the case playing and the markers' legend, before ``</body>``."""
    end = page.rfind("</body>")
    if end < 0:
        raise HeubrGaitError("the meshcat page has no </body>; expected meshcat 0.3.x's static_html")
    first = html_text.escape(f"case 1 of {len(names)}: {names[0]}")
    label = _CASE_LABEL_HTML.format(
        label_id=CASE_LABEL_ID, first=first, names=_script_json(list(names)), starts=_script_json(list(starts))
    )
    legend = _LEGEND_HTML.format(legend_id=LEGEND_ID, support=css_colour(SUPPORT_COLOR), zmp=css_colour(ZMP_COLOR))
    page = page[:end] + legend + label + page[end:]
    return page.replace("<title>MeshCat</title>", f"<title>{html_text.escape(names[0])} - heubr_gait</title>", 1)


def _translation(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def _x_range(tracks: Sequence[AnimationTrack]) -> tuple[float, float]:
    lows = [min(float(tr.q[:, 0].min()), float(tr.support_min_x.min()), float(tr.zmp_x.min())) for tr in tracks]
    highs = [max(float(tr.q[:, 0].max()), float(tr.support_max_x.max()), float(tr.zmp_x.max())) for tr in tracks]
    return min(lows), max(highs)


def _add_markers(scene: Any) -> None:
    """The support box and the ZMP sphere, under ``scene`` (the page's legend names them)."""
    # at call time: meshcat.geometry is loaded only where _add_markers runs
    import meshcat.geometry as mg

    scene[SUPPORT_NODE].set_object(
        mg.Box([1.0, SUPPORT_DEPTH_M, SUPPORT_THICKNESS_M]), mg.MeshLambertMaterial(color=SUPPORT_COLOR)
    )
    scene[ZMP_NODE].set_object(mg.Sphere(ZMP_RADIUS_M), mg.MeshLambertMaterial(color=ZMP_COLOR))


def _add_static_scene(viewer: Any, x_center: float, x_span: float) -> None:
    """Uniform background, the floor grid under the walk and the side camera."""
    for key in ("top_color", "bottom_color"):
        viewer["/Background"].set_property(key, list(BACKGROUND_RGB))
    # Side view: the camera on the -y side looking along +y, x to the right, z up.
    # meshcat 0.3.2's orbit controls always aim at the world origin, so the
    # scene (robot, markers and meshcat's floor grid) is shifted to put the
    # middle of the walk there, and the camera stays at a fixed place. Its
    # object sits under /Cameras/default/rotated, which turns three.js's y-up
    # into meshcat's z-up: world (x, y, z) = rotated (x, z, -y).
    shift = _translation(-x_center, 0.0, -CAMERA_TARGET_Z_M)
    viewer[SCENE_NODE].set_transform(shift)
    viewer["/Grid"].set_transform(shift)  # the group above the grid object, which meshcat already lays flat
    viewer["/Axes"].set_property("visible", False)
    half_width = 0.5 * max(x_span, 0.0) + 0.6
    half_height = 1.1
    distance = max(half_height, half_width / MIN_ASPECT) / math.tan(0.5 * CAMERA_VERTICAL_FOV_RAD)
    viewer["/Cameras/default/rotated/<object>"].set_property("position", [0.0, CAMERA_HEIGHT_ABOVE_TARGET_M, distance])


def _record(viewer: Any, viz: Any, frames: Sequence[_Frame], fps: float) -> Any:
    """The meshcat ``Animation`` of every key, also leaving the scene at the first key."""
    # at call time: meshcat.animation is loaded only where _record runs
    import meshcat.animation

    def show(target: Any, frame: _Frame, animated: bool) -> None:
        # A static set_transform also sets the scale (three.js decomposes the
        # matrix), so the static scale goes into the matrix; an animation key
        # takes position and quaternion from the matrix and the scale as its own track.
        viz.viewer = target
        viz.display(frame.q)
        width = max(frame.support_max_x - frame.support_min_x, MIN_SUPPORT_WIDTH_M)
        middle = 0.5 * (frame.support_min_x + frame.support_max_x)
        support = _translation(middle, 0.0, 0.5 * SUPPORT_THICKNESS_M)
        target[ZMP_NODE].set_transform(_translation(frame.zmp_x, ZMP_Y_M, SUPPORT_THICKNESS_M + ZMP_RADIUS_M))
        if animated:
            target[SUPPORT_NODE].set_transform(support)
            target[SUPPORT_NODE].set_property("scale", "vector3", [width, 1.0, 1.0])
        else:
            target[SUPPORT_NODE].set_transform(support @ np.diag([width, 1.0, 1.0, 1.0]))

    anim = meshcat.animation.Animation(default_framerate=fps)
    try:
        show(viewer, frames[0], animated=False)
        for frame in frames:
            with anim.at_frame(viewer, frame.number) as target:
                show(target, frame, animated=True)
    finally:
        viz.viewer = viewer
    return anim


def build_animation_html(
    tracks: Sequence[AnimationTrack],
    fps: float = 30.0,
    robot: Robot | None = None,
    loop: bool = True,
    pause_s: float = PAUSE_BETWEEN_CASES_S,
) -> str:
    """The self-contained page of :func:`write_animation_html`, as text.

    Raises:
        InvalidParameter: ``tracks`` not a list, no track, a track that is not an ``AnimationTrack`` or is a
            motion of another robot than ``robot``,
            ``fps`` outside [1, 240], ``pause_s`` outside [0, 10] s, or a robot whose nq is not 11.
        HeubrGaitError: the meshcat server could not be started, or the page it
            returned would fetch something over the network.
    """
    _check_fps(fps)
    if isinstance(tracks, (str, bytes, AnimationTrack)) or not isinstance(tracks, Sequence):
        raise InvalidParameter(
            "tracks", type(tracks).__name__, "must be a list of AnimationTrack", fix="pass [AnimationTrack(...), ...]"
        )
    tracks = list(tracks)
    if not tracks:
        raise InvalidParameter("tracks", tracks, "must hold at least one AnimationTrack")
    for i, track in enumerate(tracks):
        if not isinstance(track, AnimationTrack):
            raise InvalidParameter(f"tracks[{i}]", type(track).__name__, "must be an AnimationTrack")
    if not (isinstance(pause_s, (int, float)) and 0.0 <= pause_s <= 10.0):
        raise InvalidParameter("pause_s", pause_s, "must be in [0, 10] s")

    robot = as_robot(robot)
    for track in tracks:
        if track.robot and track.robot != robot.name:
            raise InvalidParameter(
                f"track {track.name!r}",
                f"a motion of {track.robot}",
                f"the page draws {robot.name}; a robot walks its own motions only",
                fix=f"pass robot=hg.robot({track.robot!r}), or the tracks of {robot.name}",
            )
    if robot.model.nq != NQ:
        raise InvalidParameter(
            "robot.model.nq", robot.model.nq, f"must be {NQ}: load the robot with a planar base (heubr_gait.load())"
        )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # see meshcat_viewer()
        # at call time: pinocchio.visualize is loaded only where build_animation_html runs
        from pinocchio.visualize import MeshcatVisualizer

    check_animation_frames([track.duration_s for track in tracks], fps, pause_s, field="fps")
    frames = _schedule(tracks, fps, pause_s)
    x_min, x_max = _x_range(tracks)
    x_center = 0.5 * (x_min + x_max)
    with meshcat_viewer() as viewer:
        _add_static_scene(viewer, x_center, x_max - x_min)
        scene = viewer[SCENE_NODE]
        _add_markers(scene)
        viz = MeshcatVisualizer(robot.model, None, robot.visual_model)
        viz.initViewer(viewer=scene, open=False)
        viz.loadViewerModel(rootNodeName=ROBOT_NODE)
        anim = _record(scene, viz, frames, fps)
        viewer.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
        html: str = viewer.static_html()
    html = _with_case_label(html, [track.name for track in tracks], case_start_times(tracks, fps, pause_s))
    remote = find_remote_fetches(html)
    if remote:
        raise HeubrGaitError(
            f"the meshcat page would fetch {len(remote)} remote resource(s) and not open offline, "
            f"first: {remote[0]!r}; check the installed meshcat (expected 0.3.x, whose static_html inlines its bundle)"
        )
    return html


def write_animation_html(
    path: str | os.PathLike[str],
    tracks: Sequence[AnimationTrack],
    fps: float = 30.0,
    robot: Robot | None = None,
    loop: bool = True,
    pause_s: float = PAUSE_BETWEEN_CASES_S,
) -> Path:
    """Write one self-contained HTML page in which the robot walks each case in turn.

    The page holds meshcat's JS bundle and the whole scene inline: it opens from
    disk with no server and no network. Per case, the robot (URDF visuals), the
    support interval (a thin green box on the floor from ``support_min_x`` to
    ``support_max_x``) and the ZMP (a red sphere on the floor) are animated at
    ``fps``; the cases play in order, each held ``pause_s`` on its last pose, and
    the whole repeats if ``loop``. The camera looks at the sagittal plane from
    the side (x to the right, z up). A label at the top left (and the page's
    title) names the case playing; a legend at the bottom left names the support
    interval and the ZMP.

    The file is written to a temporary file in the same directory and renamed
    over ``path``: a failed run leaves no half page and keeps an older page.

    Args:
        path: output file, e.g. ``DIR/animation.html``; its directory must exist.
        tracks: the cases, in playing order.
        fps: frames per second of the animation, in [1, 240]; the tracks are subsampled to it.
        robot: the :class:`~heubr_gait.robots.Robot` whose URDF visuals walk (HEUBR_1 by default).
        loop: repeat the animation forever (else play it once).
        pause_s: hold on the last pose of each case [s].

    Returns:
        The path written.

    Raises:
        InvalidParameter: see :func:`build_animation_html`, ``path`` is not a path, is a folder or a special
            file, or its directory does not exist.
        HeubrGaitError: the meshcat server could not be started, or the page would not open offline.
    """
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise InvalidParameter(
            "path", value_or_type(path, (int, float)), "must name an .html file"
        )
    out = Path(path)
    if out.is_dir():
        raise InvalidParameter("path", str(out), "is a folder", fix="name a file in it, e.g. DIR/animation.html")
    if out.exists() and not out.is_file():
        raise InvalidParameter("path", str(out), "is not a regular file", fix="name a regular .html file")
    if not out.parent.is_dir():
        raise InvalidParameter("path", str(out), f"its directory {str(out.parent)!r} must exist")
    start = time.perf_counter()
    html = build_animation_html(tracks, fps=fps, robot=robot, loop=loop, pause_s=pause_s)
    write_atomic(out, html)
    logger.debug("wrote %s (%d bytes) in %.3f s", out, len(html), time.perf_counter() - start)
    return out
