#!/usr/bin/env python3
"""Time the commands a user runs, idle and with both cores busy, and write the timings page (``--out``).

Each command runs as a whole process (wall-clock seconds), ``--runs`` times, first with nothing else running
(the load average at each run's start is printed beside every figure; it counts the measured commands
themselves, about 1 on two cores), then beside one ``yes >/dev/null`` process per core (the "loaded" column:
another job using every core). A figure is the median of the runs, with the least and the largest in
brackets. The commands, from this
checkout (``src`` first on the path, the installed entry points' code):

  import             ``python -c "import heubr_gait"``;
  refused run        ``heubr-compare-gaits --dt -1`` (exit 2, one line);
  main job, warm     ``heubr-compare-gaits --out DIR`` with the numba cache filled;
  main job, cold     the same with an empty ``NUMBA_CACHE_DIR`` (every kernel compiled);
  envelope --quick   ``heubr-envelope --quick --out DIR`` (a new DIR each run: nothing from its cache);
  simulate           ``heubr-simulate --out DIR``;
  fast tests         ``pytest -m "not slow and not browser"`` (``--tests``);
  all tests          ``pytest`` (``--all-tests``, once per condition: about 10 min idle);
  install            a new venv and ``pip install -e .`` (``--install``, once per condition).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from heubr_gait.cli.helptext import more_in_docs

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable
CLI = "from heubr_gait.cli.{0} import main; raise SystemExit(main())"


@dataclass
class Figure:
    """One command's wall times [s] under one condition, with the load average [-] at each run's start."""

    times: list[float] = field(default_factory=list)
    loads: list[float] = field(default_factory=list)

    def text(self) -> str:
        """``median (min-max), load a-b``, or ``not measured``."""
        if not self.times:
            return "not measured"
        t = sorted(self.times)
        spread = f" ({_s(t[0])}-{_s(t[-1])})" if len(t) > 1 else ""
        return f"{_s(statistics.median(t))}{spread}, load {min(self.loads):.1f}-{max(self.loads):.1f}"


def _s(seconds: float) -> str:
    return f"{seconds:.1f} s" if seconds < 90 else f"{int(seconds // 60)} min {int(round(seconds % 60)):02d} s"


def _env(numba_cache: Path | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HEUBR_GAIT_")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    if numba_cache is not None:
        env["NUMBA_CACHE_DIR"] = str(numba_cache)
    return env


def _run(cmd: list[str], env: dict[str, str], expect: int = 0, cwd: Path = ROOT) -> float:
    """Wall time [s] of ``cmd``; stops the measurement if its exit status is not ``expect``."""
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    wall = time.perf_counter() - start
    if done.returncode != expect:
        tail = done.stderr.decode(errors="replace")[-2000:]
        raise SystemExit(f"measure_times.py: error: {' '.join(cmd)} exited {done.returncode}: {tail}")
    return wall


@contextlib.contextmanager
def _busy_cores(n: int) -> Iterator[None]:
    """``n`` processes spinning on the CPU (``yes >/dev/null``) for the duration."""
    procs = [subprocess.Popen(["yes"], stdout=subprocess.DEVNULL) for _ in range(n)]
    try:
        time.sleep(2.0)
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def _commands(work: Path, args: argparse.Namespace) -> dict[str, tuple[Callable[[], float], int]]:
    """Each measured command: a function that runs it once and returns its wall time [s], and its run count."""
    warm_cache = work / "numba-warm"
    cli = lambda module, *argv: [PY, "-c", CLI.format(module), *argv]  # noqa: E731
    counter = iter(range(1_000_000))
    out = lambda name: str(work / f"{name}-{next(counter)}")  # noqa: E731  (a new folder each run: no cache)
    runs = args.runs

    def cold() -> float:
        return _run(cli("compare", "--out", out("cold"), "-q"), _env(work / f"numba-cold-{next(counter)}"))

    table: dict[str, tuple[Callable[[], float], int]] = {
        "import heubr_gait": (lambda: _run([PY, "-c", "import heubr_gait"], _env(warm_cache)), runs),
        "a refused run (`heubr-compare-gaits --dt -1`)": (
            lambda: _run(cli("compare", "--dt", "-1", "--out", out("refused")), _env(warm_cache), expect=2),
            runs,
        ),
        "main job, first run (kernels compiled)": (cold, runs),
        "main job, later runs (kernels cached)": (
            lambda: _run(cli("compare", "--out", out("warm"), "-q"), _env(warm_cache)),
            runs,
        ),
        "`heubr-envelope --quick`": (
            lambda: _run(cli("envelope", "--quick", "--out", out("envelope"), "-q"), _env(warm_cache)),
            runs,
        ),
        "`heubr-simulate`": (lambda: _run(cli("simulate", "--out", out("sim"), "-q"), _env(warm_cache)), runs),
    }
    pytest = [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
    if args.tests:
        fast = [*pytest, "-m", "not slow and not browser"]
        table['fast tests (`pytest -m "not slow and not browser"`)'] = (lambda: _run(fast, _env(warm_cache)), 1)
    if args.all_tests:
        table["all tests (`pytest`)"] = (lambda: _run(pytest, _env(warm_cache)), 1)
    if args.install:
        table["install (`pip install -e .` in a new venv)"] = (lambda: _install(work), 1)
    return table


def _install(work: Path) -> float:
    venv = work / f"venv-{time.monotonic_ns()}"
    start = time.perf_counter()
    subprocess.run([PY, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "pip"), "install", "-q", "-e", str(ROOT)]
    subprocess.run(pip, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    shutil.rmtree(venv, ignore_errors=True)
    return wall


def measure(args: argparse.Namespace) -> tuple[list[str], dict[str, dict[str, Figure]]]:
    """Every command's figures per condition (``idle``, ``loaded``)."""
    figures: dict[str, dict[str, Figure]] = {}
    with tempfile.TemporaryDirectory(prefix="heubr_gait-times-") as tmp:
        work = Path(tmp)
        table = _commands(work, args)
        _run([PY, "-c", CLI.format("compare"), "--out", str(work / "fill"), "-q"], _env(work / "numba-warm"))
        conditions = ["idle", "loaded"] if args.loaded else ["idle"]
        for condition in conditions:
            with _busy_cores(os.cpu_count() or 2) if condition == "loaded" else contextlib.nullcontext():
                for name, (once, n) in table.items():
                    fig = figures.setdefault(name, {}).setdefault(condition, Figure())
                    for _ in range(n):
                        fig.loads.append(os.getloadavg()[0])
                        fig.times.append(once())
                        print(f"{condition}: {name}: {_s(fig.times[-1])}", file=sys.stderr, flush=True)
    return conditions, figures


def markdown(conditions: list[str], figures: dict[str, dict[str, Figure]]) -> str:
    """The page: the machine, then one row per command, a column per condition."""
    cpu = _cpu_name()
    head = [
        "# Timings",
        "",
        f"Measured on {time.strftime('%Y-%m-%d')} by `scripts/measure_times.py` (run it to refresh this page) on "
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}. Wall-clock time of the whole command, "
        "the median of the runs with the least and the largest in brackets, and the load average (1 min) at the "
        "start of the runs (it counts the measured commands themselves: about 1 when nothing else runs). *Idle*: "
        "nothing else running; *loaded*: one `yes >/dev/null` per core beside it, as on a machine shared with "
        "another job. The same command on the same machine varied by up to 50 % between two such measurements an "
        "hour apart (a virtual machine on a shared host): read the ranges, not the last digit.",
        "",
        "| command | " + " | ".join(conditions) + " |",
        "|---|" + "---|" * len(conditions),
    ]
    rows = [f"| {name} | " + " | ".join(by[c].text() for c in conditions) + " |" for name, by in figures.items()]
    return "\n".join([*head, *rows, ""])


def _cpu_name() -> str:
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or "an unknown CPU"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, epilog=more_in_docs("timings.md"), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--runs", type=int, default=3, choices=range(1, 11), metavar="N", help="runs (default 3)")
    parser.add_argument("--no-loaded", dest="loaded", action="store_false", help="only the idle column")
    parser.add_argument("--tests", action="store_true", help="also time the fast test subset")
    parser.add_argument("--all-tests", action="store_true", help="also time the whole test suite (long)")
    parser.add_argument("--install", action="store_true", help="also time a new venv's pip install -e .")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "timings.md", help="the page to write")
    args = parser.parse_args(argv)
    conditions, figures = measure(args)
    text = markdown(conditions, figures)
    args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
