"""Matplotlib for figures written to files: the non-interactive backend, set before pyplot loads.
Each task's plots live in its module under `tasks/`; they import `plt` from here."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt"]
