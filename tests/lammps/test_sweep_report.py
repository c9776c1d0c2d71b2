"""`granwave report` on a sweep of one's own (not section 3's): each run's report and one summary
table (markdown, CSV, JSON) with the varied variables, V1, front speed, omega0, the status and the
failed run's error; no section-3 document. The runs' logs are read by granwave.logs and, where
LAMMPS' Python module is installed, checked against its lammps.formats.LogFile."""
import csv
import json

import numpy as np
import pytest

from lammps_run import LMP, PLUGIN, REPO


@pytest.fixture(scope="module")
def own_sweep(tmp_path_factory):
    from granwave import sweep

    tmp = tmp_path_factory.mktemp("own")
    spec = tmp / "mine.toml"
    spec.write_text(f'examples = "{REPO / "examples"}"\n'
                    '[[study]]\nname = "mud"\ndeck = "p_wave/in.p_wave"\n'
                    'vars = { nlayers = 30, nsamples = 80, mus = 0.2, kt = 2e4 }\n'
                    'grid = { mud = [0.1, 0.2] }\n'
                    '[[study]]\nname = "slip"\ndeck = "p_wave/in.p_wave"\n'
                    'vars = { nlayers = 30, nsamples = 80, mus = 0.2, mud = 0.3, kt = 2e4 }\n')
    out = tmp / "tree"
    res = sweep.run_sweep(sweep.load_spec(str(spec)), str(out), [LMP], PLUGIN, jobs=2, progress=False,
                          log=lambda s: None)
    assert len(res.done) == 2 and len(res.failed) == 1
    return out


def test_own_sweep_gets_run_reports_and_a_summary(own_sweep, capsys):
    from granwave import cli

    rep = own_sweep / "report"
    assert cli.main(["--no-progress", "report", str(own_sweep), "--out", str(rep)]) == 0
    assert not (rep / "reproduction.md").exists()
    summary = json.loads((rep / "summary.json").read_text())
    rows = {(r["study"], r["run"]): r for r in summary["runs"]}
    assert len(rows) == 3
    failed = [r for r in rows.values() if r["status"] == "run failed"]
    assert len(failed) == 1 and failed[0]["study"] == "slip"
    # the pair style's own message names the coefficients (doc/pair_gran_hooke_stickslip.rst)
    assert failed[0]["error"].startswith("ERROR") and "mud" in failed[0]["error"]
    done = [r for r in rows.values() if r["study"] == "mud"]
    assert sorted(r["varied"]["mud"] for r in done) == ["0.1", "0.2"]
    for r in done:
        # the summary's numbers are those of the run's own report.json, to the last digit
        data = json.loads((rep / r["report"]).with_name("report.json").read_text())
        q = {x["name"]: x["measured"] for x in data["quantities"]}
        assert r["V1"] == q["V1_vs_long_wave"] and r["omega0"] == q["omega0_fft"]
        assert r["front_speed"] == data["front_speed"]["velocity"]["value"]
        assert data["run"]["mud"] == float(r["varied"]["mud"]) and data["run"]["rotations"] is True
    md = (rep / "summary.md").read_text()
    assert "section 3" not in md and "run_all" not in md
    assert md.count("\n| mud |") == 2 and md.count("\n| slip |") == 1
    with open(rep / "summary.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [(t["study"], t["mud"]) for t in table] == [(r["study"], r["varied"].get("mud", ""))
                                                       for r in summary["runs"]]
    # section 3's options of the document are refused for this tree
    with pytest.raises(SystemExit, match="not section 3's"):
        cli.main(["--no-progress", "report", str(own_sweep), "--out", str(rep), "--study", "friction"])


def test_run_logs_read_as_lammps_reads_them(own_sweep):
    from granwave import logs

    formats = pytest.importorskip("lammps.formats")
    for d in (own_sweep / "mud").iterdir():
        ours = logs.read_log(d / "log.lammps", strict=True)
        ref = formats.LogFile(str(d / "log.lammps"))
        assert len(ours.runs) == len(ref.runs) >= 1
        for a, b in zip(ours.runs, ref.runs):
            assert list(a.table) == list(b)
            for name in b:
                np.testing.assert_array_equal(a.table[name], np.asarray(b[name], dtype=float))
            assert a.loop_time > 0 and a.steps == int(a.table["Step"][-1] - a.table["Step"][0])
