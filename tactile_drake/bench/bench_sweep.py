"""`tactile-drake bench sweep`: the same sweep of independent runs (the press, one run per noise
seed) on a pool of 1 and of 2 workers, side by side in one call: the wall times, their ratio
(the goal: at most 0.6 on two cores), whether the two tables are the same bytes, and the
runs' CPU time over their wall time (`cpu_share`: near 1 when each worker had its core). Each
wall time counts everything a user waits for: the workers' start, every run, the table after each.
Nothing here is a timed test."""

import os
import platform
import shutil
import time
from pathlib import Path

import yaml

from tactile_drake.base.paths import examples_dir
from tactile_drake.sweeps.sweep_runner import run_sweep
from tactile_drake.sweeps.sweep_table import RESULTS, TIMING, read_table


def bench_sweep_file(path: Path, runs: int, duration_s: float) -> Path:
    """Writes the benchmark's sweep: `runs` presses on the sponge of `duration_s` simulated."""
    sweep = {
        "base": str(examples_dir() / "scenarios" / "press_sponge.yaml"),
        "set": {"duration_s": duration_s},
        "grid": {"seed": list(range(runs))},
    }
    path.write_text(yaml.safe_dump(sweep, sort_keys=False))
    return path


def cpu_fraction(cpu_s: list, wall_s: list) -> float:
    """The runs' CPU time over their wall time: about 1 for single-threaded runs that had a core
    each; well under 1 when other processes took the cores (the ratio of wall times then says
    little about the sweep)."""
    return sum(cpu_s) / sum(wall_s)


def sweep_benchmark(out_dir, quick: bool = False, progress=print) -> dict:
    """Times the benchmark's sweep on 1 and on 2 workers into `out_dir`/workers_<n>.

    Args:
        quick: 2 runs of 0.3 s simulated (checks that the bench runs), not 6 of 3 s.
    """
    out = Path(out_dir)
    runs, duration_s = (2, 0.3) if quick else (6, 3.0)
    sweep = bench_sweep_file(out / "bench_sweep.yaml", runs, duration_s)
    wall_s, cpu_share, tables = {}, {}, {}
    for workers in (1, 2):
        folder = out / f"workers_{workers}"
        shutil.rmtree(folder, ignore_errors=True)
        start = time.perf_counter()
        result = run_sweep(sweep, folder, workers=workers, progress=False)
        wall_s[str(workers)] = time.perf_counter() - start
        tables[workers] = (folder / RESULTS).read_bytes()
        timing = read_table(folder / TIMING)
        cpu_share[str(workers)] = cpu_fraction([float(r["cpu_s"]) for r in timing], [float(r["wall_s"]) for r in timing])
        progress(f"{workers} worker(s): {result.ran} runs in {wall_s[str(workers)]:.1f} s ({result.failed} failed), CPU {100 * cpu_share[str(workers)]:.0f} % of their wall time")
    return {
        "task": "press",
        "runs": runs,
        "duration_s": duration_s,
        "wall_s": wall_s,
        "ratio_2_over_1": wall_s["2"] / wall_s["1"],
        "tables_identical": tables[1] == tables[2],
        "cpu_share": cpu_share,
        "machine": {"cores": os.cpu_count(), "cpu": platform.processor() or platform.machine()},
    }
