"""The progress bars, tqdm's on stderr: over simulated time, for long runs
(`simulated_time_bar`), and over runs, for sweeps (`run_count_bar`)."""

from tqdm import tqdm


def simulated_time_bar(total_s: float, file=None) -> tqdm:
    """A bar over `total_s` of simulated time, its rate the real-time factor:
    ` 53%|########      | 3.2 / 6.0 s simulated [00:04<00:03, 0.75s sim/s]` (simulated seconds a
    second, whether faster or slower than real time).
    Moved on to the simulated time t by `bar.update(t - bar.n)`."""
    return tqdm(
        total=total_s,
        unit="s sim",
        file=file,
        bar_format="{l_bar}{bar:30}| {n:.1f} / {total:.1f} s simulated [{elapsed}<{remaining}, {rate_noinv_fmt}]",
    )


def run_count_bar(total: int, done: int = 0, file=None) -> tqdm:
    """A bar over a sweep's `total` runs, from the `done` ones that it skips:
    ` 24%|###           | 12 / 50 runs, 1 failed [03:24<10:12]`.
    `bar.update()` for each run that finishes; the failures as `bar.set_postfix_str("1 failed")`."""
    return tqdm(
        total=total,
        initial=done,
        unit="run",
        file=file,
        bar_format="{l_bar}{bar:30}| {n_fmt} / {total_fmt} runs{postfix} [{elapsed}<{remaining}]",
    )
