"""Make the in-tree package importable without installing it."""

import os
import sys

_PY = os.path.join(os.path.dirname(__file__), "..", "..", "python")
if os.path.abspath(_PY) not in [os.path.abspath(p) for p in sys.path]:
    sys.path.insert(0, os.path.abspath(_PY))

import numpy as np  # noqa: E402
import pytest  # noqa: E402


from pyhelpers import readonly  # noqa: E402,F401  (kept importable for fixtures)


@pytest.fixture
def paper_params():
    # Section 2.2 / shared/paper/README.md: a = 1 mm, rho0 = 2000 kg/m^3, k = 1e5 N/m
    a = 1e-3
    rho0 = 2000.0
    m = rho0 * 4.0 / 3.0 * np.pi * a**3  # 8.3776e-6 kg
    return {"a": a, "d": 2 * a, "rho0": rho0, "m": m, "k": 1e5, "l0": 2 * a / np.sqrt(2)}


@pytest.fixture(params=["numpy", "native"])
def record_parser(request, monkeypatch):
    """The layer record's fast reader with each of its number parsers (granwave.io._fast_section):
    numpy's, and the C parser of src/record_reader.cpp, which tools/build.sh builds (required
    under tools/test.sh, GRANWAVE_REQUIRE_LAMMPS; a plain pytest run without it skips that case)."""
    from granwave import io as gio

    fn = None
    if request.param == "native":
        fn = gio._load_native()
        if fn is None:
            why = (f"the C record parser is not built ({gio.NATIVE_LIBRARY} beside granwave/io.py or "
                   "$GRANWAVE_RECORD_LIB)")
            if os.environ.get("GRANWAVE_REQUIRE_LAMMPS"):
                pytest.fail(why)
            pytest.skip(why)
    monkeypatch.setattr(gio, "_NATIVE", fn)
    return request.param
