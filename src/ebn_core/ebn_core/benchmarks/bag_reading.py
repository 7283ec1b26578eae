"""The "from bags" row of ``ebn bench learn``: reading and learning N bags against a bare MCAP read.

The baseline is mcap's own reader iterating every message of the same .mcap files (no decoding):
the least any reader of these files can do in Python. In alternating rounds of the same process
(so both see the same load on a shared machine) the benchmark times:

- **bare**: ``mcap.reader.make_reader(file).iter_messages()`` over every file;
- **read**: :func:`ebn_core.io.bag_folders.load_demonstrations`, the read stage of ``ebn learn``;
- **learn**: read plus :meth:`Learner.fit`, all the stages of ``ebn learn``'s ``time (s)`` line;
- **read with --skill**: the read stage of ``ebn learn --skill go_to_ball`` (the skill file loaded
  as given), against the same bare read and against the read stage above, which reads the paper's
  world through the same shipped skill file (one reader since the paper-only one went; target: as
  fast as it, ratio <= 1.1).

Reported: minimum and median of each over the rounds and the ratios of the minima (the least
disturbed round of each; the medians' ratios beside them), against the targets read <= 2x bare and
learn <= 3x bare. The row runs in a child process so its memory is its own: what the first read
holds per bag (resident growth / bags: the demonstrations and nothing else, so flat in the number of
bags) and the peak with the fit.

Also measured: the import time of the heavy modules, each in a fresh interpreter, and the imports
``ebn learn`` itself pays (``python -X importtime``), beside the stages.
"""

from __future__ import annotations

import json
import multiprocessing
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Final

TARGET_READ_RATIO: Final = 2.0
TARGET_LEARN_RATIO: Final = 3.0
TARGET_SKILL_READ_RATIO: Final = 1.1  # the read with --skill against the paper's read stage
HEAVY_MODULES: Final = ("numpy", "sklearn", "numba", "rosbags", "mcap", "yaml")


def mcap_files(paths: list[Path]) -> list[Path]:
    """The .mcap files of bag directories and bare .mcap files, in order."""
    files: list[Path] = []
    for path in paths:
        files.extend(sorted(path.glob("*.mcap")) if path.is_dir() else [path])
    return files


def bare_read(files: list[Path]) -> int:
    """Iterate every message of the files with mcap's reader; the number of messages."""
    from mcap.reader import make_reader

    count = 0
    for file in files:
        with file.open("rb") as stream:
            for _schema, _channel, _message in make_reader(stream).iter_messages():
                count += 1
    return count


def _bag_paths(folder: Path) -> list[Path]:
    from ebn_core.io.bag_folders import expand_bag_argument

    return expand_bag_argument(str(folder))


def record_bags(folder: Path, count: int, *, seed: int) -> Path:
    """Write ``count`` of experiment 1's training demonstrations as bags into ``folder``."""
    from ebn_core.io.bags import write_demonstration_bag
    from ebn_core.worlds.episode import record_demonstrations

    for demonstration in record_demonstrations("exp1", count, seed=seed):
        write_demonstration_bag(demonstration, folder)
    return folder


def _rounds(folder: Path, rounds: int, method: str, discretization: str) -> dict[str, Any]:
    import gc

    from ebn_core.io.bag_folders import load_demonstrations
    from ebn_core.learning.learner import Learner

    paths = _bag_paths(folder)
    files = mcap_files(paths)
    from ebn_core.skills.bag_source import demonstration_reader
    from ebn_core.skills.skill_file import load_skill

    learner = Learner("go_to_ball", method=method, discretization=discretization, reaction="auto")
    paper_reader = demonstration_reader()  # the paper's world: its shipped go_to_ball.yaml
    # imports, caches
    learner.fit(load_demonstrations([str(path) for path in paths[:5]], read=paper_reader)[0])
    skill_reader = demonstration_reader(load_skill("go_to_ball"))
    load_demonstrations([str(path) for path in paths[:5]], read=skill_reader)
    bare_read(files[:5])
    gc.collect()
    before = _resident_kib()
    held = 0
    bare: list[float] = []
    read: list[float] = []
    learn: list[float] = []
    skill_read: list[float] = []
    messages = demonstrations = skipped = 0
    for index in range(max(1, rounds)):
        gc.collect()
        started = time.perf_counter()
        messages = bare_read(files)
        bare.append(time.perf_counter() - started)
        gc.collect()
        started = time.perf_counter()
        loaded, skips = load_demonstrations([str(folder)], read=paper_reader)
        read.append(time.perf_counter() - started)
        if index == 0:  # first round: what the read keeps (the demonstrations), before the fit
            held = _resident_kib() - before
        learner.fit(loaded)
        learn.append(time.perf_counter() - started)
        demonstrations, skipped = len(loaded), len(skips)
        del loaded
        gc.collect()
        started = time.perf_counter()
        load_demonstrations([str(folder)], read=skill_reader)
        skill_read.append(time.perf_counter() - started)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {
        "bags": len(paths),
        "demonstrations": demonstrations,
        "skipped": skipped,
        "messages": messages,
        "rounds": len(bare),
        "bare_read_s": _summary(bare),
        "read_s": _summary(read),
        "learn_s": _summary(learn),
        "read_ratio": round(min(read) / min(bare), 3),
        "learn_ratio": round(min(learn) / min(bare), 3),
        "read_ratio_median": round(statistics.median(r / b for r, b in zip(read, bare, strict=True)), 3),
        "learn_ratio_median": round(statistics.median(r / b for r, b in zip(learn, bare, strict=True)), 3),
        "skill_read_s": _summary(skill_read),
        "skill_read_ratio": round(min(skill_read) / min(bare), 3),
        "skill_read_ratio_median": round(
            statistics.median(r / b for r, b in zip(skill_read, bare, strict=True)), 3
        ),
        "skill_vs_read": round(min(skill_read) / min(read), 3),
        "skill_vs_read_median": round(
            statistics.median(s / r for s, r in zip(skill_read, read, strict=True)), 3
        ),
        "rss_before_reading_mib": round(before / 1024, 1),
        "read_holds_kib_per_bag": round(held / max(1, len(paths)), 2),
        "peak_rss_mib": round(peak / 1024, 1),  # ru_maxrss: KiB on Linux; includes the fit
        "targets": {
            "read_ratio": TARGET_READ_RATIO,
            "learn_ratio": TARGET_LEARN_RATIO,
            "skill_vs_read": TARGET_SKILL_READ_RATIO,
        },
    }


def _resident_kib() -> int:
    """The resident set size now (Linux /proc; 0 where unavailable)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            return int(statm.read().split()[1]) * resource.getpagesize() // 1024
    except (OSError, ValueError, IndexError):
        return 0


def _summary(times: list[float]) -> dict[str, float]:
    return {"min": round(min(times), 6), "median": round(statistics.median(times), 6)}


def _child(folder: str, rounds: int, method: str, discretization: str, queue: Any) -> None:
    queue.put(_rounds(Path(folder), rounds, method, discretization))


def measure_from_bags(
    folder: Path, *, rounds: int = 5, method: str = "tree", discretization: str = "mdlp"
) -> dict[str, Any]:
    """The "from bags" row on the bags in ``folder`` (see the module docstring)."""
    # spawn: a fresh interpreter, so the memory is the row's and not the parent's
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    child = context.Process(target=_child, args=(str(folder), rounds, method, discretization, queue))
    child.start()
    result: dict[str, Any] = queue.get()
    child.join()
    result["folder"] = str(folder)
    return result


_LOADED_MARK: Final = "heavy modules loaded:"


def _import_seconds(code: str) -> tuple[float, list[str]]:
    """Total import time of running ``code`` in a fresh interpreter, and the heavy modules it loaded."""
    probe = (
        f"{code}\nimport sys\n"
        f"loaded = ','.join(m for m in {HEAVY_MODULES!r} if m in sys.modules)\n"
        f"print({_LOADED_MARK!r}, loaded, file=sys.stderr)"
    )
    completed = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", probe], capture_output=True, text=True, check=False
    )
    total_us = 0
    loaded: list[str] = []
    for line in completed.stderr.splitlines():
        if line.startswith(_LOADED_MARK):
            loaded = [name for name in line[len(_LOADED_MARK) :].strip().split(",") if name]
            continue
        fields = line.split("|")
        top_level = len(fields) == 3 and not fields[2].startswith("  ")  # its cumulative time counts
        if line.startswith("import time:") and top_level and fields[1].strip().isdigit():
            total_us += int(fields[1])
    return total_us / 1e6, loaded


def measure_imports(bags: Path | None = None, modules: tuple[str, ...] = HEAVY_MODULES) -> dict[str, Any]:
    """Import time of each heavy module (fresh interpreter each), and of ``ebn learn`` on ``bags``.

    For ``ebn learn``: its imports (``-X importtime``, which adds a little of its own), the heavy
    modules it loaded, and in a second, plain run the process's wall time beside the stage total
    it prints (the rest is interpreter start, imports and writing the files).
    """
    result: dict[str, Any] = {
        "modules_s": {name: round(_import_seconds(f"import {name}")[0], 3) for name in modules}
    }
    if bags is None:
        return result
    with tempfile.TemporaryDirectory(prefix="ebn-bench-imports-") as scratch:
        network = Path(scratch) / "net.yaml"
        arguments = ["learn", str(bags), "--goals", "go_to_ball", "-o", str(network), "--force", "--json"]
        seconds, loaded = _import_seconds(f"from ebn_core.cli import main\nmain({arguments!r})")
        started = time.perf_counter()
        completed = subprocess.run(
            [sys.executable, "-m", "ebn_core.cli", *arguments], capture_output=True, text=True, check=False
        )
        process = time.perf_counter() - started
    stages = None
    if completed.returncode in (0, 3):
        stages = json.loads(completed.stdout).get("total_s")
    result["ebn_learn"] = {
        "imports_s": round(seconds, 3),
        "heavy_modules": loaded,
        "process_s": round(process, 3),
        "stages_s": stages,
    }
    return result
