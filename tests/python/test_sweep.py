"""granwave.sweep: spec checking, run expansion, resume and failures.

The engine is a stand-in script that records its -var arguments and
exits 1 when given -var fail yes: these tests check the runner's
bookkeeping, not physics (tests/lammps/test_sweep_lammps.py runs LAMMPS).
"""
import json
import os
import sys
import textwrap

import pytest

from granwave import sweep

ENGINE = textwrap.dedent("""\
    import json, sys, time
    args = sys.argv[1:]
    v = {args[i + 1]: args[i + 2] for i in range(len(args)) if args[i] == "-var"}
    with open("vars.json", "w") as fh:
        json.dump(v, fh)
    with open("calls.txt", "a") as fh:
        fh.write("1\\n")
    time.sleep(float(v.get("sleep", "0")))
    sys.exit(1 if v.get("fail") == "yes" else 0)
""")


def _spec(tmp_path, body):
    (tmp_path / "deck").mkdir(exist_ok=True)
    (tmp_path / "deck" / "in.scene").write_text("# a deck\n")
    p = tmp_path / "spec.toml"
    p.write_text('examples = "."\n' + textwrap.dedent(body))
    return str(p)


def _engine(tmp_path):
    e = tmp_path / "engine.py"
    e.write_text(ENGINE)
    return [sys.executable, str(e)]


def test_expand_is_grid_product_times_runs(tmp_path):
    spec = _spec(tmp_path, """
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        vars = { nlayers = 20 }
        grid = { kt = [0, 2e4], pol = ["z", "x"] }
        runs = [{ mus = 0.5 }, { mus = 0.001, mud = 0.0005 }]
    """)
    runs = sweep.expand(sweep.load_spec(spec))
    assert len(runs) == 2 * 2 * 2
    assert len({r.name for r in runs}) == 8
    first = runs[0]
    assert first.vars == {"nlayers": "20", "kt": "0", "pol": "z", "mus": "0.5"}
    # floats are written as LAMMPS reads them, without a spurious ".0"
    assert {r.vars["kt"] for r in runs} == {"0", "20000"}


@pytest.mark.parametrize("body,needle", [
    ('[[study]]\nname = "a b"\ndeck = "deck/in.scene"\n', "'name'"),
    ('[[study]]\nname = "a"\ndeck = "deck/missing"\n', "does not exist"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\ngrid = { kt = [] }\n', "grid.kt"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\nvars = { outdir = "x" }\n', "'outdir'"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\nvars = { kt = "1 2" }\n', "white space"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\nranks = 0\n', "'ranks'"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\ncolour = 1\n', "colour"),
    ('[[study]]\nname = "a"\ndeck = "deck/in.scene"\n[[study]]\nname = "a"\ndeck = "deck/in.scene"\n', "twice"),
    ("[[study]\n", "not valid TOML"),
])
def test_bad_spec_names_the_key(tmp_path, body, needle):
    with pytest.raises(sweep.SweepError, match=None) as exc:
        sweep.load_spec(_spec(tmp_path, body))
    assert needle in str(exc.value)


def test_runs_resume_and_failures(tmp_path):
    spec = _spec(tmp_path, """
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        grid = { gamman = [0, 0.1, 1.0] }
        runs = [{ fail = "no" }, { fail = "yes" }]
    """)
    studies = sweep.load_spec(spec)
    out = tmp_path / "out"
    logs = []
    res = sweep.run_sweep(studies, str(out), _engine(tmp_path), "/p.so", jobs=2, progress=False, log=logs.append)
    assert len(res.done) == 3 and len(res.failed) == 3 and not res.skipped
    for r in res.done:
        d = out / "s" / r.name
        got = json.loads((d / "vars.json").read_text())
        assert got["plugin"] == "/p.so" and got["outdir"] == "." and got["gamman"] == r.vars["gamman"]
        assert json.loads((d / "done.json").read_text())["returncode"] == 0
    for r in res.failed:
        assert (out / "s" / r.name / "failed.json").exists()
        assert not (out / "s" / r.name / "done.json").exists()
    assert any("failed" in line for line in logs)
    # again: the finished runs are skipped, the failed ones run again
    res2 = sweep.run_sweep(studies, str(out), _engine(tmp_path), "/p.so", jobs=2, progress=False, log=logs.append)
    assert len(res2.skipped) == 3 and len(res2.failed) == 3 and not res2.done
    for r in res.done:
        assert (out / "s" / r.name / "calls.txt").read_text().count("1") == 1
    # a changed -var set is not "done"
    studies2 = sweep.load_spec(_spec(tmp_path, """
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        vars = { nlayers = 10 }
        grid = { gamman = [0, 0.1, 1.0] }
        runs = [{ fail = "no" }]
    """))
    res3 = sweep.run_sweep(studies2, str(out), _engine(tmp_path), "/p.so", jobs=2, progress=False, log=logs.append)
    assert len(res3.done) == 3 and not res3.skipped
    tree = sweep.read_tree(str(out))
    assert [s["name"] for s in tree["studies"]] == ["s"]
    assert len(sweep.study_runs(str(out), "s")) == 3


def test_runs_go_side_by_side(tmp_path):
    # four runs of 0.5 s on two slots take about 1 s, not 2 s
    spec = _spec(tmp_path, """
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        grid = { i = [1, 2, 3, 4] }
        vars = { sleep = 0.5 }
    """)
    res = sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), _engine(tmp_path), "/p.so", jobs=2,
                          progress=False, log=lambda s: None)
    assert len(res.done) == 4
    assert res.wall_s < 1.9


def test_missing_engine_is_a_failed_run(tmp_path):
    spec = _spec(tmp_path, '[[study]]\nname = "a"\ndeck = "deck/in.scene"\n')
    logs = []
    res = sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), [str(tmp_path / "no-such-lmp")], "/p.so",
                          progress=False, log=logs.append)
    assert len(res.failed) == 1
    assert "cannot start" in (tmp_path / "o" / "a" / "run" / "lmp.out").read_text()


def test_only_unknown_study(tmp_path):
    spec = _spec(tmp_path, '[[study]]\nname = "a"\ndeck = "deck/in.scene"\n')
    with pytest.raises(sweep.SweepError, match="no study named"):
        sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), ["x"], "/p.so", only=["b"], progress=False)


def test_section3_spec_is_valid():
    spec = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "section3.toml")
    studies = sweep.load_spec(spec)
    runs = sweep.expand(studies)
    names = {s.name for s in studies}
    # every study of section 3 (issue list): friction, damping, polydispersity, wavelengths,
    # anisotropy, cross-section, velocity source
    assert {"friction", "damping", "polydisperse", "p_wave", "anisotropy", "cross_section", "velocity"} <= names
    damping = [r for r in runs if r.study == "damping"]
    assert len(damping) >= 9 and any(float(r.vars["gamman"]) >= 1.0 for r in damping)


def test_multi_rank_runs_take_their_slots_at_once(tmp_path):
    # two runs of 2 ranks on 2 slots: one after the other, never both waiting for one slot
    spec = _spec(tmp_path, """
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        grid = { i = [1, 2, 3] }
        vars = { sleep = 0.3 }
        ranks = 2
    """)
    # the stand-in engine ignores mpirun: give a launcher that drops "-np N"
    launcher = tmp_path / "mpirun.py"
    launcher.write_text("import subprocess, sys\nsys.exit(subprocess.call(sys.argv[3:]))\n")
    res = sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), _engine(tmp_path), "/p.so", jobs=2,
                          mpirun=[sys.executable, str(launcher)], progress=False, log=lambda s: None)
    assert len(res.done) == 3
    assert res.wall_s > 0.85    # serial: 3 x 0.3 s


def test_python_engine_command(tmp_path):
    r = sweep.RunSpec("s", "run", "/d/in.x", {"kt": "0"}, {}, 1)
    cmd = sweep._command(r, [sweep.PYTHON_ENGINE], "/p.so", "/d", ["mpirun"])
    assert cmd[:3] == [sys.executable, "-m", "granwave.sweep_run"] and "-in" in cmd
