"""Text progress bars: over simulated time, for long runs; over runs, for sweeps."""

import sys
import time


class _Bar:
    """What both bars share: the stream, refreshed in place on a terminal and one line at a time
    in a log file, and the bar itself."""

    def __init__(self, width: int, stream):
        self._width = width
        self._stream = stream or sys.stderr
        self._start = time.perf_counter()
        self._interactive = self._stream.isatty()

    def _write(self, fraction: float, text: str) -> None:
        filled = int(round(fraction * self._width))
        self._stream.write(
            ("\r" if self._interactive else "")
            + f"[{'#' * filled}{'.' * (self._width - filled)}] {text}"
            + ("" if self._interactive else "\n")
        )
        self._stream.flush()

    def close(self) -> None:
        if self._interactive:
            self._stream.write("\n")
        self._stream.flush()


class ProgressBar(_Bar):
    """Prints `[#####.....]  3.2 / 6.0 s sim, RTF 0.7` to stderr, refreshed in place."""

    def __init__(self, total_s: float, width: int = 30, stream=None):
        super().__init__(width, stream)
        self._total = total_s
        self._printed_tenths = -1

    def update(self, sim_time_s: float) -> None:
        fraction = min(sim_time_s / self._total, 1.0) if self._total > 0 else 1.0
        if not self._interactive:  # a log file: one line every tenth of the run
            tenths = int(fraction * 10 + 1e-9)
            if tenths == self._printed_tenths:
                return
            self._printed_tenths = tenths
        elapsed = time.perf_counter() - self._start
        rtf = sim_time_s / elapsed if elapsed > 0 else 0.0
        self._write(fraction, f"{sim_time_s:5.1f} / {self._total:.1f} s simulated, real-time factor {rtf:.2f}")


class CountBar(_Bar):
    """Prints `[#####.....] 12 / 50 runs, 1 failed, 3.4 min, about 10.2 min left` to stderr: one
    line a run when the stream is a log file, refreshed in place on a terminal."""

    def __init__(self, total: int, done: int = 0, width: int = 30, stream=None):
        super().__init__(width, stream)
        self._total = total
        self._done = done
        self._started_with = done
        self._failed = 0

    def update(self, failed: bool = False) -> None:
        """One more run finished (`failed`: it failed)."""
        self._done += 1
        self._failed += int(failed)
        self.show()

    def show(self) -> None:
        fraction = self._done / self._total if self._total else 1.0
        elapsed = time.perf_counter() - self._start
        ran = self._done - self._started_with
        left = f", about {elapsed / ran * (self._total - self._done) / 60:.1f} min left" if ran and self._done < self._total else ""
        failed = f", {self._failed} failed" if self._failed else ""
        self._write(fraction, f"{self._done} / {self._total} runs{failed}, {elapsed / 60:.1f} min{left}")
