"""Helpers shared by several test files (plain functions: ``from conftest import ...``).

Nothing here imports ``rmp_gym``: ``test_render.py`` loads the renderer by path and must
run before the package's compiled extension is built.
"""

from __future__ import annotations

import multiprocessing
import sys

import numpy as np


def start_method() -> str:
    """The multiprocessing start method for tests of subprocess vector envs: fork is
    quick, but from Python 3.12 on forking a multi-threaded process warns (an error
    here); spawn always works."""
    if sys.version_info < (3, 12) and "fork" in multiprocessing.get_all_start_methods():
        return "fork"
    return "spawn"


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    """How many pixels of two frames differ visibly (summed RGB difference above 30)."""
    return int((np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 30).sum())
