"""Writing results so that no crash leaves a torn file: a temporary file in the same folder,
then a rename over the final name (atomic on one file system)."""

import os
import shutil
import tempfile
from pathlib import Path


def write_atomically(path: Path, write) -> Path:
    """Writes `path` through `write(binary file)` into a temporary file in the same folder, then
    renames it over `path`: a crash mid-write leaves the old file or none, never a torn one."""
    path = Path(path)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(handle, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def plot_atomically(task, log, summary, out_dir: Path, station) -> list:
    """The task's figures drawn into a temporary folder beside `out_dir`'s files, then each renamed
    into place (atomic per file)."""
    staging = Path(tempfile.mkdtemp(dir=out_dir, prefix=".plots."))
    try:
        paths = []
        for drawn in task.plot(log, summary, staging, station) or []:
            final = out_dir / Path(drawn).name
            os.replace(drawn, final)
            paths.append(final)
        return paths
    finally:
        shutil.rmtree(staging, ignore_errors=True)
