"""Matplotlib for figures written to files. Each task's plots live in its module under `tasks/`
and call `pyplot()` when they draw: matplotlib is loaded then (with its non-interactive
backend), not whenever a task's diagram is built (it costs a process about 25 MB and a second)."""


def pyplot():
    """matplotlib.pyplot with the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, dpi: int = 100):
    """Lays `fig` out, writes it to `path` (a PNG at `dpi`) and closes it; returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
