"""The linearity guard of a wave on a frictional packing (granwave.linearity, doc/packing.md
"Linear amplitude"): a loose frictional packing (prepared at mu 0.4) driven at in.wave's default
shift, 1e-2 of the mean overlap, passes; driven at 0.4 of the overlap it avalanches and is
flagged, and the shift the guard names passes again.

The reference of the energy balance is LAMMPS' own thermo (ke, c_rot: erotate/sphere of all
atoms, pe; f_source: the source's work), not in.wave's energy.dat: the held slabs are at rest
at every thermo step of a step source, so ke + c_rot + pe is the packing's energy there.
"""
import os
import subprocess
import sys

import numpy as np
import pytest

from helpers import thermo
from lammps_run import PLUGIN, REPO

from granwave import analysis, linearity, report
from granwave.pack import read_metadata
from granwave.run import load_run

DECKS = REPO / "examples" / "packing"


def _run(*args):
    proc = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert proc.returncode == 0, proc.stderr
    return proc


@pytest.fixture(scope="module")
def loose(tmp_path_factory):
    pk = tmp_path_factory.mktemp("guard") / "pack"
    _run("-m", "granwave", "pack", "--out", pk, "--deck", DECKS / "in.pack", "--plugin", PLUGIN, "--n", 300,
         "--aspect", 3, "--kn", "1e5", "--kt", "5e4", "--mus", 0.4, "--mud", 0.3, "--mu-prep", 0.4,
         "--dist", "uniform", "--spread", 0.1, "--seed", 4711)
    return pk


def _wave(pk, name, amplitude=None):
    out = pk.parent / name
    out.mkdir()
    extra = [] if amplitude is None else ["-var", "amplitude", f"{amplitude:.6g}"]
    _run("-m", "granwave.sweep_run", "-in", DECKS / "in.wave", "-log", out / "log.lammps", "-screen", "none",
         "-var", "plugin", PLUGIN, "-var", "packing", pk, "-var", "outdir", out,
         "-var", "record", REPO / "examples" / "common" / "record.lmp", "-var", "crossings", 4, *extra)
    run = load_run(str(out))
    res = analysis.analyse_run(run, run_dir=str(out))
    return out, run, res


# thermo_modify format float %.10g (record.lmp): each printed value within half a unit of its
# 10th digit, 5e-10 of itself
THERMO_DIGITS = 5e-10


def _released_from_thermo(out):
    """Released energy over max|W| at the thermo rows, and the bound of its print rounding."""
    th = thermo((out / "log.lammps").read_text())
    e = th["KinEng"] + th["c_rot"] + th["PotEng"]
    w = th["f_source"]
    scale = np.max(np.abs(w))
    size = np.abs(th["KinEng"]) + np.abs(th["c_rot"]) + np.abs(th["PotEng"])
    rounding = THERMO_DIGITS * (np.abs(w) + size + size[0]) / scale
    return (w - (e - e[0])) / scale, rounding


def test_default_shift_passes_and_an_avalanche_is_flagged(loose):
    overlap_d0 = float(read_metadata(loose / "packing.txt")["overlap_mean"])
    out, run, calm = _wave(loose, "calm")
    g = calm.linearity
    assert g is not None and not g.flagged, g.reasons
    # the thermo's released energy at its rows: within the work, as the guard found
    assert np.max(_released_from_thermo(out)[0]) < linearity.RELEASE_TOLERANCE
    assert "Linear: neither threshold is passed" in report.report_markdown(report.report_data(run, calm))

    out, run, hit = _wave(loose, "avalanche", 0.4 * overlap_d0)
    g = hit.linearity
    assert g.flagged and g.released_ratio > linearity.RELEASE_TOLERANCE
    # the thermo's last row already shows more released than the source did as work (its rows
    # are a subset of the samples: the guard's maximum is at least as large, to the thermo's
    # print rounding; energy.dat is written to 17 digits)
    released, rounding = _released_from_thermo(out)
    assert released[-1] > linearity.RELEASE_TOLERANCE
    assert g.released_ratio >= np.max(released - rounding)
    text = report.report_markdown(report.report_data(run, hit))
    assert "NOT LINEAR" in text and f"{g.amplitude_to:.3g} m" in text

    # the shift it names passes
    _, _, again = _wave(loose, "again", g.amplitude_to / float(read_metadata(loose / "packing.txt")["diameter"]))
    assert not again.linearity.flagged, again.linearity.reasons


@pytest.mark.slow
def test_the_loose_column_of_the_avalanche_trial(tmp_path):
    # a 60-d0 column of 1,200 spheres prepared at mu 0.4 (kn 2e5, kt 1e5 N/m, mu 0.4/0.3, 1e5 Pa,
    # the kind of packing in which a shift of delta/30 avalanched): at delta/30 the guard fires,
    # at 1e-3 delta it does not (doc/packing.md, "Linear amplitude")
    pk = tmp_path / "pack"
    _run("-m", "granwave", "pack", "--out", pk, "--deck", DECKS / "in.pack", "--plugin", PLUGIN, "--n", 1200,
         "--aspect", 15, "--kn", "2e5", "--kt", "1e5", "--mus", 0.4, "--mud", 0.3, "--mu-prep", 0.4,
         "--dist", "uniform", "--spread", 0.1, "--seed", 1)
    overlap_d0 = float(read_metadata(pk / "packing.txt")["overlap_mean"])
    _, _, hit = _wave(pk, "third", overlap_d0 / 30)
    assert hit.linearity.flagged and hit.linearity.released_ratio > linearity.RELEASE_TOLERANCE
    _, _, calm = _wave(pk, "tiny", 1e-3 * overlap_d0)
    assert not calm.linearity.flagged, calm.linearity.reasons


def test_coherence_record_against_a_dump(loose, tmp_path):
    # coherence.dat (fix ave/chunk of in.wave) against the same sums from a plain dump of the
    # mobile particles: layers of l0 from the source slab's top, each particle in its layer of
    # step 0 (where it stands in the dump at step 0)
    extra = tmp_path / "dump.lmp"
    extra.write_text("dump gw_test mobile custom 120 ${outdir}/atoms.dump id mass z vx vy vz\n"
                     "dump_modify gw_test sort id format float %.17g\n")
    out = loose.parent / "dumped"
    out.mkdir()
    _run("-m", "granwave.sweep_run", "-in", DECKS / "in.wave", "-log", out / "log.lammps", "-screen", "none",
         "-var", "plugin", PLUGIN, "-var", "packing", loose, "-var", "outdir", out,
         "-var", "record", REPO / "examples" / "common" / "record.lmp", "-var", "crossings", 2, "-var", "extra", extra)
    from helpers import read_dump

    from granwave import coherence

    run = load_run(str(out))
    rec = coherence.read_chunks(str(out / "coherence.dat"))
    e_coh, e = coherence.energies(rec.mass, rec.momentum, rec.mv2)
    snaps = read_dump(out / "atoms.dump")
    z0 = run.params.z_source
    layer = np.floor((snaps[0][1]["z"] - z0) / run.params.l0).astype(int)
    n = rec.count.shape[1]
    assert len(snaps) >= 3
    for step, a in snaps:
        i = int(np.nonzero(rec.steps == step)[0][0])
        m, v = a["mass"], np.stack([a["vx"], a["vy"], a["vz"]], axis=1)
        assert step == 0 or np.all(e[i] > 0)  # the wave (or the column's drift) moves every layer
        for j in range(n):
            sel = layer == j
            assert rec.count[i, j] == sel.sum()
            ke = 0.5 * np.sum(m[sel, None] * v[sel] ** 2) / sel.sum()
            kc = 0.5 * np.sum(np.sum(m[sel, None] * v[sel], axis=0) ** 2) / m[sel].sum() / sel.sum()
            # 12 digits written: each mean to 5e-12 of itself, E_coh to that of the terms' scale E
            assert abs(e[i, j] - ke) <= 1e-10 * ke + 1e-300
            assert abs(e_coh[i, j] - kc) <= 1e-10 * ke + 1e-300
