"""The studies of section 3, each over the runs of a sweep tree (granwave.sweep).

A study module declares ``STUDIES`` (the sweep study names it reads, first
the main one) and three functions:

* ``analyse(runs) -> dict``: ``runs`` maps each study name of ``STUDIES``
  present in the tree to its finished runs (``granwave.sweep.study_runs``:
  dicts with ``dir``, ``vars``, ``varied``); returns JSON-able numbers.
* ``plot(result, runs, out_dir) -> list``: writes PNG figures into
  ``out_dir`` and returns their file names.
* ``markdown(result, figures) -> str``: the study's section of
  doc/reproduction.md (the paper's value, ours, the relative difference,
  and the reason of every difference above 1 %).

:func:`granwave.reproduction.write_reproduction` calls them in ``ORDER``.
"""

from __future__ import annotations

import importlib
from typing import List

#: Module names, in the order of the paper's section 3.
ORDER: List[str] = ["waves", "velocity", "damping", "anisotropy", "friction", "polydisperse", "cross_section"]


def module(name: str):
    return importlib.import_module(f"{__name__}.{name}")
