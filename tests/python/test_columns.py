"""The layer record's layout is written once per language: the C++ enum of
the engine-neutral record (src/stress_layer.h, used by compute stress/layer of
LAMMPS and of LIGGGHTS) and granwave.columns.
They must name the same columns in the same order."""
import re
from pathlib import Path

from granwave import columns

HEADER = Path(__file__).resolve().parents[2] / "src" / "stress_layer.h"


def test_python_layout_is_the_compute_layout():
    enum = re.search(r"enum Column \{([^}]*)\}", HEADER.read_text()).group(1)
    names = [n.strip() for n in enum.split(",")]
    assert names[-1] == "NCOLUMNS"
    cxx = {n.lower(): i for i, n in enumerate(names[:-1])}
    # the C++ names of the first three columns, in the Python record's names
    rename = {"index": "layer", "position": "z", "count": "count"}
    cxx = {rename.get(k, k): v for k, v in cxx.items()}
    assert cxx == dict(columns.LAYER_COLUMNS)
