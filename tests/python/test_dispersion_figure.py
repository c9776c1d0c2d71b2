"""The dispersion map of a run (granwave.figures.plot_dispersion): the coherent ridge's
cut-off of a run on a packing is drawn where it ends, and only when it ends inside the map."""

import dataclasses

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from granwave import analysis as ana, chain, coherence as coh, figures, run as grun  # noqa: E402

A, KN = 1e-3, 1e5                      # paper particle (section 2.2)
M = 2000 * 4 / 3 * np.pi * A**3
K = 2 * KN
DT_MD = 0.02 / np.sqrt(K / M)
L0 = 2 * A / np.sqrt(2)


@pytest.fixture(scope="module")
def crystal(tmp_path_factory):
    """(RunData, RunAnalysis) of a 60-layer layer chain with a Ricker source."""
    path = tmp_path_factory.mktemp("chain")
    r = chain.simulate_chain(60, K, M, DT_MD, 3000, sample_every=5, amplitude=2e-7, waveform="ricker",
                             param=0.3 * 2 * np.sqrt(K / M) / (2 * np.pi))
    chain.write_run_dir(str(path), r, L0, KN, M, A, timestep=DT_MD, extra={"waveform": "ricker", "amplitude": 2e-7})
    run = grun.load_run(str(path))
    return run, ana.analyse_run(run)


def _cutoff_marks(ax):
    return [line for line in ax.lines if line.get_label().startswith("coherent ridge ends")]


def test_the_cutoff_is_drawn_where_the_ridge_ends(crystal):
    run, res = crystal
    assert res.cutoff is None    # a crystal's run has no coherent-ridge cut-off
    ax = figures.plot_dispersion(run, res)
    assert not _cutoff_marks(ax)
    k_cut = 0.4 * np.pi / L0
    cut = coh.RidgeCutoff(k_cut=k_cut, omega_cut=1.5e5, n_k=7, threshold=0.4, reaches_edge=False)
    ax = figures.plot_dispersion(run, dataclasses.replace(res, cutoff=cut))
    (mark,) = _cutoff_marks(ax)
    assert mark.get_xdata()[0] == k_cut and mark.get_ydata()[0] == 1.5e5
    assert "0.400 pi/l0" in mark.get_label()
    assert any(line.get_xdata()[0] == k_cut and line.get_linestyle() == ":" for line in ax.lines)
    # a ridge that holds to the map's edge has no cut-off inside it: nothing drawn
    ax = figures.plot_dispersion(run, dataclasses.replace(res, cutoff=dataclasses.replace(cut, reaches_edge=True)))
    assert not _cutoff_marks(ax)
    import matplotlib.pyplot as plt

    plt.close("all")
