#!/usr/bin/env python3
"""Measure how long heubr_gait takes to start and write docs/performance.md.

Measured in fresh interpreters, with this checkout's ``src`` first on the path (what an install would run):
  import             ``python -c "import heubr_gait"``, the median of 5;
  main job, cold     ``scripts/compare_gaits.py --out DIR`` with an empty temporary ``NUMBA_CACHE_DIR``
                     (every kernel compiled), and the time to its first progress line;
  main job, warm     the same command again with that cache (the median of 2);
  compilation        the cold job once more in one interpreter with numba's compile events recorded: the
                     seconds each kernel took to compile, its callees excluded;
  imports            ``python -X importtime -c "import heubr_gait"``: the slowest top-level packages.
Nothing here depends on how the package was installed; the install and the test suite are not timed.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import platform
import re
import runpy
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAIN_JOB = [str(ROOT / "scripts" / "compare_gaits.py")]
TARGET_RATIO = 2.5


def _env(cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "HEUBR_GAIT_"))}
    env["NUMBA_CACHE_DIR"] = str(cache)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


def _timed(cmd: list[str], env: dict[str, str]) -> tuple[float, float | None]:
    """(wall time [s], time to the first stderr line [s] or None) of ``cmd``; fails if it fails."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    first, tail = None, []
    for line in proc.stderr:
        first = time.perf_counter() - start if first is None else first
        tail = [*tail[-20:], line]
    if proc.wait() != 0:
        raise SystemExit(f"measure_startup.py: error: {' '.join(cmd)} failed: {''.join(tail)}")
    return time.perf_counter() - start, first


def _compile_profile(out: str) -> None:
    """Run the main job in this interpreter, print {kernel: exclusive compile seconds} as JSON on stdout."""
    from numba.core import event

    recorder = event.RecordingListener()
    event.register("numba:compile", recorder)
    sys.argv = [MAIN_JOB[0], "--out", out, "--quiet"]
    try:
        runpy.run_path(MAIN_JOB[0], run_name="__main__")
    except SystemExit as e:
        if e.code:
            raise
    exclusive: dict[str, float] = collections.defaultdict(float)
    stack: list[list] = []
    for ts, ev in recorder.buffer:
        func = ev.data["dispatcher"].py_func
        module = func.__module__.removeprefix("heubr_gait.compiled.")
        name = f"{module}.{func.__name__}" if module != func.__module__ else f"numba internals ({module})"
        if ev.is_start:
            stack.append([name, ts, 0.0])
            continue
        name, started, children = stack.pop()
        exclusive[name] += ts - started - children
        if stack:
            stack[-1][2] += ts - started
    print(json.dumps(exclusive))


def _imports(env: dict[str, str]) -> list[tuple[str, float]]:
    """The slowest packages ``import heubr_gait`` imports, with their cumulative time [s]."""
    err = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import heubr_gait"], env=env, capture_output=True, text=True
    ).stderr
    top: dict[str, float] = {}
    for line in err.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( +)(\S+)", line)
        if m and "." not in m.group(3) and not m.group(3).startswith("_"):
            top[m.group(3)] = max(top.get(m.group(3), 0.0), int(m.group(1)) / 1e6)
    return sorted(top.items(), key=lambda kv: -kv[1])[:6]


def measure() -> dict:
    with tempfile.TemporaryDirectory(prefix="heubr_gait-startup-") as tmp:
        tmp_path = Path(tmp)
        env = _env(tmp_path / "numba")
        imports = sorted(_timed([sys.executable, "-c", "import heubr_gait"], env)[0] for _ in range(5))
        cold, first = _timed([sys.executable, *MAIN_JOB, "--out", str(tmp_path / "cold")], env)
        warm = [_timed([sys.executable, *MAIN_JOB, "--out", str(tmp_path / f"warm{i}")], env)[0] for i in range(2)]
        env_profile = _env(tmp_path / "numba_profile")
        profile = subprocess.run(
            [sys.executable, __file__, "--compile-profile", str(tmp_path / "profile")],
            env=env_profile, capture_output=True, text=True, check=True,
        ).stdout  # fmt: skip
        return {
            "date": time.strftime("%Y-%m-%d"),
            "machine": _machine(),
            "import_s": statistics.median(imports),
            "cold_s": cold,
            "cold_first_line_s": first,
            "warm_s": statistics.median(warm),
            "compile_s": json.loads(profile.strip().splitlines()[-1]),
            "imports": _imports(env),
        }


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        names = re.findall(r"model name\s*:\s*(.+)", Path("/proc/cpuinfo").read_text())
        cpu = names[0] if names else cpu
    except OSError:
        pass
    import numba
    import numpy

    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numba {numba.__version__}, "
        f"numpy {numpy.__version__}, load average {os.getloadavg()[0]:.1f} at the start"
    )


def render(m: dict) -> str:
    ratio = m["cold_s"] / m["warm_s"]
    compile_total = sum(m["compile_s"].values())
    kernels = sorted(m["compile_s"].items(), key=lambda kv: -kv[1])
    top = kernels[:8]
    rest = compile_total - sum(v for _, v in top)
    lines = [
        "# Start-up time",
        "",
        f"Measured on {m['date']} by `scripts/measure_startup.py` (run it to refresh this page) on {m['machine']}.",
        "",
        "| what | time |",
        "|---|---|",
        f"| `import heubr_gait` | {m['import_s']:.1f} s |",
        f"| main job (`scripts/compare_gaits.py --out DIR`), first run: kernels compiled and cached | "
        f"{m['cold_s']:.0f} s |",
        f"| its first line on stderr (naming the compilation) | {m['cold_first_line_s']:.1f} s |",
        f"| main job, later runs (the cached kernels loaded) | {m['warm_s']:.1f} s |",
        f"| first run / later run | {ratio:.1f}x (target {TARGET_RATIO}x: "
        f"{'met' if ratio <= TARGET_RATIO else 'not met'}) |",
        "",
        "## What dominates the first run",
        "",
        f"numba compiles the kernels of `heubr_gait.compiled` once per machine (about {compile_total:.0f} s of "
        "compilation, in the job's first case) and caches them on disk (`NUMBA_CACHE_DIR`, else beside the sources, "
        "else `~/.cache/numba`, else a private temporary folder); later runs load them. Seconds of compilation per "
        "kernel, the kernels it calls excluded:",
        "",
        "| kernel | compile |",
        "|---|---|",
        *[f"| `{name}` | {secs:.1f} s |" for name, secs in top],
        f"| {len(kernels) - len(top)} others | {rest:.1f} s |",
        "",
        f"`split_qp` (the force split's active set, one function with its helpers inlined) is "
        f"{m['compile_s'].get('split_qp.split_qp', 0.0) / compile_total:.0%} of the compilation: numba's type "
        "inference and lowering of a large function, not LLVM's optimisation of many small ones. Compiling it "
        "without the inlining saves about 2 s of the first run but makes every force split 15 % slower, so it "
        "stays inlined.",
        "",
        f"The target ({TARGET_RATIO}x) needs the compilation under about "
        f"{(TARGET_RATIO - 1) * m['warm_s']:.0f} s; it is {compile_total:.0f} s, more than half of it one kernel "
        "whose compile time only a restructuring of the force split's solver could cut (not done: the results "
        "must stay bit for bit). What was cheap is done: the trajectory evaluation of the planner's check is "
        "compiled once instead of once per trajectory, the job compiles no kernel it does not call, and no "
        "plotting or simulation package is imported before it is used.",
        "",
        "Imports (`python -X importtime -c \"import heubr_gait\"`, cumulative): "
        + ", ".join(f"{name} {secs:.2f} s" for name, secs in m["imports"])
        + ". matplotlib, mujoco and dask are imported only by the commands that use them; sympy only by the tests.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "performance.md", help="the page to write")
    parser.add_argument("--json", action="store_true", help="also print the figures as JSON")
    parser.add_argument("--compile-profile", metavar="DIR", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.compile_profile:
        _compile_profile(args.compile_profile)
        return 0
    m = measure()
    args.out.write_text(render(m))
    if args.json:
        print(json.dumps(m, indent=1))
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
