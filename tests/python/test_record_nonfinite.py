"""NaN and inf values of a layer record are named, and no measurement reads one silently.

A step-driven P-wave layer chain (granwave.chain) is written as a run
directory; copies of it get NaN (as LAMMPS prints it: "nan" or "-nan") or
inf written into single values of layers.dat. The record notes must name
each such value by field, layer and sample; a measurement whose input holds
one is refused with a reason naming it, and a measurement that does not read
one gives the clean run's value to the last bit (the same arithmetic on the
same numbers).
"""
import shutil

import numpy as np
import pytest

from granwave import analysis as ana, chain, columns as gcol, report, run as grun
from test_report_any_run import A, DT_MD, EVERY, K, KN, L0, M, W    # the paper's particle, its P-wave chain

N = 80
AMPLITUDE = 2e-7


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A step-driven 80-layer chain, 1.6 crossing times long (the far end's
    reflection ends every layer's usable record before the last sample)."""
    d = tmp_path_factory.mktemp("nonfinite") / "clean"
    r = chain.simulate_chain(N, K, M, DT_MD, int(1.6 * N / W / DT_MD), sample_every=EVERY, amplitude=AMPLITUDE,
                             waveform="step")
    chain.write_run_dir(str(d), r, L0, KN, M, A, timestep=DT_MD,
                        extra={"waveform": "step", "amplitude": AMPLITUDE})
    run = grun.load_run(str(d))
    return d, run, ana.analyse_run(run)


def _spoiled(clean_dir, tmp_path, values):
    """A copy of the run with {(field, layer, sample): text} written into layers.dat."""
    d = tmp_path / "spoiled"
    shutil.copytree(clean_dir, d)
    path = d / "layers.dat"
    lines = path.read_text().splitlines(keepends=True)
    for (name, layer, sample), text in values.items():
        k = 3 + sample * (N + 1) + 1 + layer    # 3 comment lines, then "step rows" and N rows per sample
        fields = lines[k].split()
        assert int(fields[0]) == layer + 1
        fields[1 + gcol.LAYER_COLUMNS[name]] = text
        lines[k] = " ".join(fields) + "\n"
    path.write_text("".join(lines))
    return grun.load_run(str(d))


def _missing(res, quantity):
    return [why for what, why in res.missing if what.startswith(quantity)]


def test_clean_run_has_no_notes_and_measures_everything(clean):
    _, run, res = clean
    assert run.notes == ()
    assert res.linear is not None and res.fit is not None and res.front[0] is not None
    assert res.missing == ()


def test_a_nan_in_the_tracked_stress_and_velocity_is_named_and_refused(clean, tmp_path):
    clean_dir, run0, res0 = clean
    layer = 30
    # a sample inside layer 30's usable record, after the front has passed it
    sample = int(0.5 * res0.t_end[layer] / run0.params.dt)
    run = _spoiled(clean_dir, tmp_path, {("szz", layer, sample): "nan", ("vz", layer, sample): "-nan"})
    notes = [n for n in run.notes if n.kind == "nonfinite"]
    texts = sorted(n.text for n in notes)
    assert len(notes) == 2, texts
    where = f"NaN at layer {layer}, sample {sample}"
    assert any(t.endswith(f"szz (c_s[3]) is {where} (step {sample * EVERY})")
               for t in texts), texts
    assert any(f"vz (c_v[3]) is {where}" in t for t in texts), texts
    res = ana.analyse_run(run)
    # the peak tracking read layer 30 up to its record's end: refused, naming the value
    assert res.linear is None and res.track is None
    assert any(f"szz is {where}" in why for why in _missing(res, "peak tracking")), res.missing
    # the dispersion's window holds the sample: refused, naming it
    assert any(f"the velocity field is {where}" in why for why in _missing(res, "dispersion")), res.missing
    text = report.report_markdown(report.report_data(run, res))
    assert f"szz (c_s[3]) is {where}" in text          # the record notes
    assert f"szz is {where}" in text                   # the reason V1 is not measured


def test_values_no_measurement_reads_are_named_and_change_nothing(clean, tmp_path):
    clean_dir, run0, res0 = clean
    last = run0.t.size - 1
    # layer 60's usable record ends before the last sample (the far end's reflection)
    assert res0.t_end[60] < run0.t[last]
    run = _spoiled(clean_dir, tmp_path, {("sxx", 12, 40): "inf", ("szz", 60, last): "nan"})
    texts = sorted(n.text for n in run.notes if n.kind == "nonfinite")
    assert len(texts) == 2, texts
    assert any(f"sxx (c_s[1]) is inf at layer 12, sample 40" in t for t in texts), texts
    assert any(f"szz (c_s[3]) is NaN at layer 60, sample {last}" in t for t in texts), texts
    res = ana.analyse_run(run)
    assert res.missing == ()
    assert res.linear.velocity == res0.linear.velocity
    assert res.fit.velocity == res0.fit.velocity
    assert res.front[0].velocity == res0.front[0].velocity
    assert np.array_equal(res.track.peaks.time, res0.track.peaks.time)


def test_a_nan_in_the_front_fit_displacement_refuses_the_front_only(clean, tmp_path):
    clean_dir, run0, res0 = clean
    layer = int(res0.layers[len(res0.layers) // 2])
    sample = int(0.5 * np.min(res0.t_end[res0.layers]) / run0.params.dt)
    run = _spoiled(clean_dir, tmp_path, {("uz", layer, sample): "nan"})
    res = ana.analyse_run(run)
    assert res.front[0] is None and f"uz is NaN at layer {layer}, sample {sample}" in res.front[1]
    # the stress and velocity are untouched: V1 and the dispersion as in the clean run
    assert res.linear.velocity == res0.linear.velocity
    assert res.fit.velocity == res0.fit.velocity


def test_many_values_are_counted_past_the_named_ones(clean, tmp_path):
    clean_dir, run0, _ = clean
    last = run0.t.size - 1
    values = {("syy", j, last): "nan" for j in range(N)}
    run = _spoiled(clean_dir, tmp_path, values)
    (note,) = [n for n in run.notes if n.kind == "nonfinite"]
    assert note.n_samples == N
    assert f"syy (c_s[2]) is not finite at {N} values" in note.text
    assert f"and {N - 20} more, the last NaN at layer {N - 1}, sample {last}" in note.text
