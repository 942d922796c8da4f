"""What an independent re-run of the hostile battery (issue 31) found after the fixes, each now a test.

A foot that names one mesh thousands of times reads it once (and a foot of too many mesh files is refused);
a dangling ``--cache-dir`` is refused before any work; a toe split of the wrong type is the package's own
error; the package's first import is the signal guard, so a command interrupted while it loads ends in one
line; the two maintenance scripts end a signal in one line too.
"""

from __future__ import annotations

import ast
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

import heubr_gait as hg
from heubr_gait.exceptions import InvalidParameter, ModelLoadError
from heubr_gait.inputs.validation import check_cache_dir
from heubr_gait.robots import sole
from heubr_gait.robots.automatic import reduce_urdf
from support.paths import ROOT
from support.robots import NAMED
from support.urdf_texts import tiny_biped_values


def _box_stl(path: Path, length_m: float = 0.2) -> Path:
    """A binary STL of a box ``length_m`` x 0.08 x 0.02 m (12 triangles), its bottom at z = -0.01 m."""
    x, y, z = 0.5 * length_m, 0.04, 0.01
    corners = [(sx * x, sy * y, sz * z) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6)]
    faces += [(0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    data = bytearray(b"\0" * 80 + struct.pack("<I", len(faces)))
    for face in faces:
        data += struct.pack("<3f", 0.0, 0.0, 0.0)
        for i in face:
            data += struct.pack("<3f", *corners[i])
        data += b"\0\0"
    path.write_bytes(bytes(data))
    return path


def _mesh_foot(names: list[str]) -> str:
    return "".join(
        f'<collision><origin xyz="0.03 0 -0.06"/><geometry><mesh filename="{n}"/></geometry></collision>' for n in names
    )


def test_a_foot_naming_one_mesh_2000_times_reads_the_file_once_and_finds_the_boxs_sole(tmp_path):
    _box_stl(tmp_path / "foot.stl")
    path = tmp_path / "repeated.urdf"
    path.write_text(tiny_biped_values(foot=_mesh_foot(["foot.stl"] * 2000)))
    sole._mesh_vertices.cache_clear()
    model = reduce_urdf(path)
    info = sole._mesh_vertices.cache_info()
    assert info.misses == 1 and info.hits >= 2 * 2000 - 1  # both feet, every reference but the first a hit
    # the mesh is the 0.2 m box primitive of the small biped's own foot: the same sole, the same contacts
    boxed = tmp_path / "boxed.urdf"
    boxed.write_text(tiny_biped_values())
    expected = reduce_urdf(boxed).contacts
    for name, xz in model.contacts.items():
        assert xz == pytest.approx(expected[name], abs=1e-6), name


def test_a_foot_of_more_mesh_files_than_the_bound_is_refused_in_one_line_before_reading_them(tmp_path):
    n = sole.MAX_FOOT_MESH_FILES + 1
    for i in range(n):
        _box_stl(tmp_path / f"m{i}.stl")
    path = tmp_path / "many.urdf"
    path.write_text(tiny_biped_values(foot=_mesh_foot([f"m{i}.stl" for i in range(n)])))
    sole._mesh_vertices.cache_clear()
    with pytest.raises(ModelLoadError) as caught:
        reduce_urdf(path)
    message = str(caught.value)
    assert f"names {n} mesh files, more than the bound {sole.MAX_FOOT_MESH_FILES}" in message, message
    assert "\n" not in message and sole._mesh_vertices.cache_info().misses == 0


def test_the_cached_vertices_are_read_only_and_a_rewritten_file_is_read_again(tmp_path):
    stl = _box_stl(tmp_path / "foot.stl")
    first = sole.mesh_vertices(stl, (1.0, 1.0, 1.0))
    assert not first.flags.writeable and first[:, 0].max() == pytest.approx(0.1)
    time.sleep(0.01)
    _box_stl(stl, length_m=0.4)
    again = sole.mesh_vertices(stl, (1.0, 1.0, 1.0))
    assert again[:, 0].max() == pytest.approx(0.2)


def test_a_dangling_cache_dir_link_is_refused_naming_it(tmp_path):
    link = tmp_path / "cache"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(InvalidParameter, match="is a link to nothing") as caught:
        check_cache_dir(link)
    assert "\n" not in str(caught.value)
    (tmp_path / "real").mkdir()
    assert check_cache_dir(tmp_path / "real") == tmp_path / "real"


@pytest.mark.parametrize("toe", ["x", 0.8, {"ball_fraction": 0.8}])
def test_a_toe_split_that_is_not_a_toesplit_is_the_packages_error(toe):
    with pytest.raises(InvalidParameter, match="is not a ToeSplit"):
        hg.robot("g1", toe=toe)


def test_an_unknown_robot_names_the_known_ones_without_assuming_a_command_line():
    with pytest.raises(hg.HeubrGaitError) as caught:
        hg.robot(5)
    message = str(caught.value)
    assert ", ".join(NAMED) in message and "name a known robot" in message


def test_the_packages_first_import_is_the_signal_guard_before_any_slow_module():
    tree = ast.parse((ROOT / "src" / "heubr_gait" / "__init__.py").read_text())
    imports = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
    real = [n for n in imports if not (isinstance(n, ast.ImportFrom) and n.module == "__future__")]
    assert isinstance(real[0], ast.Import) and real[0].names[0].name == "heubr_gait.cli.startup"


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_the_sampling_script_interrupted_in_its_search_exits_in_one_line_and_writes_nothing(tmp_path, signum):
    out = tmp_path / "sets.json"
    script = ROOT / "scripts" / "sample_parameter_sets.py"
    proc = subprocess.Popen(
        [sys.executable, str(script), "--robot", "romeo", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stderr is not None
    first = proc.stderr.readline()  # its first progress line: the search has begun (the run's handler is on)
    assert first, "the script ended before its first progress line"
    proc.send_signal(signum)
    _, rest = proc.communicate(timeout=120)
    lines = [line for line in rest.splitlines() if line.strip()]
    assert proc.returncode == 128 + signum, rest
    assert lines == ["sample_parameter_sets.py: interrupted; previous outputs kept"], rest
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def _command_process(body: str) -> subprocess.CompletedProcess[str]:
    """Python running ``body`` as the process of ``heubr-compare-gaits`` (the guard installed at import)."""
    code = "import sys\nsys.argv[0] = 'heubr-compare-gaits'\nimport heubr_gait\n" + body
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)


def test_a_signal_during_the_interpreters_teardown_after_a_run_cannot_kill_it_without_a_word():
    # an object whose teardown sends SIGINT: Python restores the default handlers while it finalizes, so the
    # process died of the signal (exit -2, nothing said) after its outputs were published; a command now ends
    # with its recorded status before that teardown
    body = (
        "import os, signal\n"
        "from heubr_gait.cli.startup import record_exit\n"
        "class Late:\n"
        "    def __del__(self):\n"
        "        os.kill(os.getpid(), signal.SIGINT)\n"
        "late = Late()\n"
        "sys.exit(record_exit(0))\n"
    )
    done = _command_process(body)
    assert (done.returncode, done.stderr) == (0, "")


def test_a_signal_in_an_exit_hook_after_a_published_run_gets_its_one_true_line():
    body = (
        "import atexit, os, signal\n"
        "from heubr_gait.cli.startup import record_exit\n"
        "from heubr_gait.io.interrupts import state\n"
        "state.published = True\n"
        "atexit.register(lambda: os.kill(os.getpid(), signal.SIGTERM))\n"
        "sys.exit(record_exit(0))\n"
    )
    done = _command_process(body)
    assert done.returncode == 143
    assert done.stderr == "heubr-compare-gaits: interrupted; the new outputs are complete\n"
