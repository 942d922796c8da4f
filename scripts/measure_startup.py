#!/usr/bin/env python3
"""Measure how long heubr_gait takes to start, print cold and warm times with the load, and write docs/performance.md.

Measured in fresh interpreters, with this checkout's ``src`` first on the path (what an install would run):
  import             ``python -c "import heubr_gait"``, the median of 5;
  main job, cold     ``scripts/compare_gaits.py --out DIR`` with an empty temporary ``NUMBA_CACHE_DIR``
                     (every kernel compiled), and the time to its first progress line;
  main job, warm     the same command again right after, with that cache;
                     ``--pairs N`` cold/warm pairs (default 2), each pair in the same minute, so that their
                     ratio holds under a load that changes: the medians and the ratio of each pair are printed
                     with the 1-minute load average (``os.getloadavg()``) before and after each run;
  compilation        the kernels of ``heubr_gait.compiled.warmup.KERNELS`` compiled one by one in one
                     interpreter with an empty cache: seconds per kernel (wall and CPU), the kernels it calls
                     that are not compiled yet included;
  imports            ``python -X importtime -c "import heubr_gait"``: the slowest top-level packages.
Nothing here depends on how the package was installed; the install and the test suite are not timed.
``--no-page`` prints the figures only (docs/performance.md is left as it is).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import re
import resource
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


@dataclasses.dataclass(frozen=True)
class Timed:
    """One run of a command.

    Wall time [s], CPU time of the run and its child processes [s], time to its first stderr line [s] (None: no
    line), and the 1-minute load average before and after it.
    """

    wall_s: float
    cpu_s: float
    first_line_s: float | None
    load_before: float
    load_after: float

    @property
    def load(self) -> str:
        """``load 3.1-3.4``: the 1-minute load average before and after the run."""
        return f"load {self.load_before:.1f}-{self.load_after:.1f}"


def _timed(cmd: list[str], env: dict[str, str]) -> Timed:
    """Run ``cmd`` (its stderr read line by line) and time it; fails if it fails."""
    load_before = os.getloadavg()[0]
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    first, tail = None, []
    for line in proc.stderr:
        first = time.perf_counter() - start if first is None else first
        tail = [*tail[-20:], line]
    if proc.wait() != 0:
        raise SystemExit(f"measure_startup.py: error: {' '.join(cmd)} failed: {''.join(tail)}")
    wall = time.perf_counter() - start
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu_after.ru_utime - cpu_before.ru_utime) + (cpu_after.ru_stime - cpu_before.ru_stime)
    return Timed(wall, cpu, first, load_before, os.getloadavg()[0])


def _compile_profile() -> None:
    """Compile every kernel of a run one by one (empty cache); print {kernel: [wall s, CPU s]} as JSON on stdout."""
    from heubr_gait.compiled.warmup import KERNELS, compile_one

    seconds = {}
    for kernel in KERNELS:
        wall, cpu = time.perf_counter(), time.process_time()
        compile_one(kernel)
        seconds[kernel.label] = [time.perf_counter() - wall, time.process_time() - cpu]
    print(json.dumps(seconds))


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


def measure(pairs: int = 2) -> dict:
    """The figures of the page, ``pairs`` cold/warm pairs of the main job among them."""
    with tempfile.TemporaryDirectory(prefix="heubr_gait-startup-") as tmp:
        tmp_path = Path(tmp)
        env = _env(tmp_path / "numba_import")
        imports = sorted(_timed([sys.executable, "-c", "import heubr_gait"], env).wall_s for _ in range(5))
        runs = []
        for i in range(pairs):
            env = _env(tmp_path / f"numba{i}")  # empty: the cold run compiles every kernel, the warm one loads them
            cold = _timed([sys.executable, *MAIN_JOB, "--out", str(tmp_path / f"cold{i}")], env)
            warm = _timed([sys.executable, *MAIN_JOB, "--out", str(tmp_path / f"warm{i}")], env)
            runs.append((cold, warm))
            _say_pair(i + 1, pairs, cold, warm)
        profile = subprocess.run(
            [sys.executable, __file__, "--compile-profile"],
            env=_env(tmp_path / "numba_profile"), capture_output=True, text=True, check=True,
        ).stdout  # fmt: skip
        colds, warms = [c for c, _ in runs], [w for _, w in runs]
        loads = [x for r in colds + warms for x in (r.load_before, r.load_after)]
        return {
            "date": time.strftime("%Y-%m-%d"),
            "machine": _machine(),
            "import_s": statistics.median(imports),
            "cold_s": statistics.median(c.wall_s for c in colds),
            "cold_first_line_s": statistics.median(c.first_line_s or 0.0 for c in colds),
            "warm_s": statistics.median(w.wall_s for w in warms),
            "ratio": statistics.median(c.wall_s / w.wall_s for c, w in runs),
            "cpu_ratio": statistics.median(c.cpu_s / w.cpu_s for c, w in runs),
            "pairs": [[dataclasses.asdict(c), dataclasses.asdict(w)] for c, w in runs],
            "load": [min(loads), max(loads)],
            "compile_s": json.loads(profile.strip().splitlines()[-1]),
            "imports": _imports(env),
        }


def _say_pair(i: int, n: int, cold: Timed, warm: Timed) -> None:
    """Print one cold/warm pair on stdout: times, CPU times, loads and the ratios."""
    print(
        f"pair {i} of {n}: cold {cold.wall_s:.1f} s (CPU {cold.cpu_s:.1f} s, {cold.load}; first line after "
        f"{cold.first_line_s or 0.0:.1f} s), warm {warm.wall_s:.1f} s (CPU {warm.cpu_s:.1f} s, {warm.load}); "
        f"cold/warm {cold.wall_s / warm.wall_s:.2f}x (CPU {cold.cpu_s / warm.cpu_s:.2f}x; target {TARGET_RATIO}x)",
        flush=True,
    )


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
    ratio = m["ratio"]
    compile_cpu = {name: secs[1] for name, secs in m["compile_s"].items()}
    compile_total = sum(compile_cpu.values())
    kernels = sorted(compile_cpu.items(), key=lambda kv: -kv[1])
    top = kernels[:8]
    rest = compile_total - sum(v for _, v in top)
    pairs = [f"{c['wall_s']:.0f} s / {w['wall_s']:.1f} s = {c['wall_s'] / w['wall_s']:.1f}x (load "
             f"{c['load_before']:.1f}-{w['load_after']:.1f})" for c, w in m["pairs"]]  # fmt: skip
    from heubr_gait.compiled.warmup import SECOND_PROCESS

    apart = sum(compile_cpu.get(name, 0.0) for name in SECOND_PROCESS)
    lines = [
        "# Start-up time",
        "",
        f"Measured on {m['date']} by `scripts/measure_startup.py` (run it to refresh this page) on {m['machine']}; "
        f"1-minute load average {m['load'][0]:.1f} to {m['load'][1]:.1f} during the runs.",
        "",
        "| what | time |",
        "|---|---|",
        f"| `import heubr_gait` | {m['import_s']:.1f} s |",
        f"| main job (`scripts/compare_gaits.py --out DIR`), first run: kernels compiled and cached | "
        f"{m['cold_s']:.0f} s |",
        f"| its first line on stderr (naming the compilation) | {m['cold_first_line_s']:.1f} s |",
        f"| main job, later runs (the cached kernels loaded) | {m['warm_s']:.1f} s |",
        f"| first run / later run, each pair measured one after the other | {ratio:.1f}x (target {TARGET_RATIO}x: "
        f"{'met' if ratio <= TARGET_RATIO else 'not met'}; CPU time {m['cpu_ratio']:.1f}x) |",
        "",
        f"The pairs (first run / later run): {'; '.join(pairs)}.",
        "",
        "## What dominates the first run",
        "",
        f"numba compiles the kernels of `heubr_gait.compiled` once per machine (about {compile_total:.0f} s of "
        "CPU time) and caches them on disk (`NUMBA_CACHE_DIR`, else beside the sources, else `~/.cache/numba`, "
        "else a private temporary folder); later runs load them. The first run compiles them before its work "
        "(`heubr_gait.compiled.warmup`), one line per kernel (`compiling kernel k of n: ...`) and a `still "
        "compiling` line every 5 s while one takes long; with two cores the force split "
        f"(about {apart:.0f} s) compiles at the same time in a second process. Seconds of CPU time per kernel, "
        "compiled one by one (a kernel's callees counted with the first kernel that calls them):",
        "",
        "| kernel | compile |",
        "|---|---|",
        *[f"| `{name}` | {secs:.1f} s |" for name, secs in top],
        f"| {len(kernels) - len(top)} others | {rest:.1f} s |",
        "",
        f"`split_qp.split_qp` (the force split's active set, one function with its helpers inlined by numba) is "
        f"{compile_cpu.get('split_qp.split_qp', 0.0) / compile_total:.0%} of the compilation: typing and lowering "
        "one large function, and about a quarter numba copying the inlined helpers' code; the active set is "
        "inlined at one call site (the warm start and the cold start share it), not two, which took a third off "
        "it with the same forces bit for bit. Compiling it without "
        "the inlining saves a further 1-2 s but makes every force split about 35 % slower, so it stays inlined.",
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
    parser.add_argument("--no-page", action="store_true", help="print the figures only; write no page")
    parser.add_argument("--pairs", type=int, default=2, help="cold/warm pairs of the main job (default 2)")
    parser.add_argument("--json", action="store_true", help="also print the figures as JSON")
    parser.add_argument("--compile-profile", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.compile_profile:
        _compile_profile()
        return 0
    if args.pairs < 1:
        parser.error(f"--pairs {args.pairs} is not a number of runs; give 1 or more")
    m = measure(args.pairs)
    print(
        f"main job: cold {m['cold_s']:.1f} s, warm {m['warm_s']:.1f} s (medians), cold/warm {m['ratio']:.2f}x "
        f"(CPU {m['cpu_ratio']:.2f}x; target {TARGET_RATIO}x), load {m['load'][0]:.1f}-{m['load'][1]:.1f}"
    )
    for name, (wall, cpu) in sorted(m["compile_s"].items(), key=lambda kv: -kv[1][1]):
        print(f"  compile {name}: {cpu:.1f} s CPU, {wall:.1f} s wall")
    if args.json:
        print(json.dumps(m, indent=1))
    if not args.no_page:
        args.out.write_text(render(m))
        print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
