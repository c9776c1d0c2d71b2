"""granwave.sweep: spec checking, run expansion, resume and failures.

The engine is a stand-in script that records its -var arguments and
exits 1 when given -var fail yes: these tests check the runner's
bookkeeping, not physics (test_sweep_drives_lammps in
tests/lammps/test_section3.py runs LAMMPS through it).

Concurrency is proven by events, never by wall time: with -var meet DIR the
stand-in writes DIR/started-<i>.  In mode "pair" a run that is the n-th to
start, n odd, runs until an (n+1)-th has started: it finishes only if another
run started beside it.  The wait times out after HANG_S and exits 3: that
only turns a hang into a failed run.  In mode
"serial" a run records which runs had started before it and were not done
(no done.json, which the runner writes after the engine exits).
"""
import json
import os
import sys
import textwrap

import pytest

from granwave import sweep

# a run waits this long for an event before it gives up (exit 3): far above the
# start-up of a few Python processes, it only detects a hang
HANG_S = 120

ENGINE = textwrap.dedent("""\
    import glob, json, os, sys, time
    args = sys.argv[1:]
    v = {args[i + 1]: args[i + 2] for i in range(len(args)) if args[i] == "-var"}
    with open("vars.json", "w") as fh:
        json.dump(v, fh)
    with open("calls.txt", "a") as fh:
        fh.write("1\\n")
    meet = v.get("meet")
    if meet:
        def started():
            return sorted(os.path.basename(f)[8:] for f in glob.glob(os.path.join(meet, "started-*[0-9]")))
        me = v["i"]
        if v["mode"] == "serial":
            # the runs that started before this one and have no done.json yet (the
            # runner writes it after the engine exited, before it frees the slots)
            with open(os.path.join(meet, "seen-" + me), "w") as fh:
                json.dump([i for i in started() if not os.path.exists(f"../i-{i}/done.json")], fh)
        mine = os.path.join(meet, "started-" + me)
        with open(mine + ".tmp", "w"):
            pass
        os.replace(mine + ".tmp", mine)    # seen whole or not at all
        if v["mode"] == "pair":
            # the n-th run to start (n odd) waits for the (n+1)-th to start
            n = len(started())
            deadline = time.monotonic() + float(v["hang_s"])
            while len(started()) < n + n % 2:
                if time.monotonic() > deadline:
                    sys.exit(3)    # no run started beside this one
                time.sleep(0.01)
        else:
            # not a measurement: holds the run open, so that a runner that wrongly
            # started two at once would start the second inside the first
            time.sleep(0.2)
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


def _meet(tmp_path, mode):
    d = tmp_path / "meet"
    d.mkdir()
    return d, f"meet = {json.dumps(str(d))}, mode = \"{mode}\", hang_s = {HANG_S}"


def test_runs_go_side_by_side(tmp_path):
    # four runs on two slots: the first and third to start each wait until one
    # more has started, so they finish only if two ran at once (one after the
    # other, the first waits in vain: exit 3, a failed run)
    meet, meet_vars = _meet(tmp_path, "pair")
    spec = _spec(tmp_path, f"""
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        grid = {{ i = [1, 2, 3, 4] }}
        vars = {{ {meet_vars} }}
    """)
    res = sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), _engine(tmp_path), "/p.so", jobs=2,
                          progress=False, log=lambda s: None)
    exits = {r.name: json.loads((tmp_path / "o" / "s" / r.name / "failed.json").read_text())["returncode"]
             for r in res.failed}
    assert not exits, f"exit 3: no run started beside it: {exits}"
    assert len(res.done) == 4
    assert sorted(p.name for p in meet.glob("started-*")) == [f"started-{i}" for i in (1, 2, 3, 4)]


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
    # every study of the paper's section 3: friction, damping, polydispersity, wavelengths,
    # anisotropy, cross-section, velocity source
    assert {"friction", "damping", "polydisperse", "p_wave", "anisotropy", "cross_section", "velocity"} <= names
    damping = [r for r in runs if r.study == "damping"]
    assert len(damping) >= 9 and any(float(r.vars["gamman"]) >= 1.0 for r in damping)


def test_multi_rank_runs_take_their_slots_at_once(tmp_path):
    # runs of 2 ranks on 2 slots: one after the other, never both waiting for one
    # slot.  Each run records the runs that had started before it and were not
    # done (no done.json) when it started: none, for every run, when the runner
    # starts a run only after the one before it has ended
    meet, meet_vars = _meet(tmp_path, "serial")
    spec = _spec(tmp_path, f"""
        [[study]]
        name = "s"
        deck = "deck/in.scene"
        grid = {{ i = [1, 2, 3] }}
        vars = {{ {meet_vars} }}
        ranks = 2
    """)
    # the stand-in engine ignores mpirun: give a launcher that drops "-np N"
    launcher = tmp_path / "mpirun.py"
    launcher.write_text("import subprocess, sys\nsys.exit(subprocess.call(sys.argv[3:]))\n")
    res = sweep.run_sweep(sweep.load_spec(spec), str(tmp_path / "o"), _engine(tmp_path), "/p.so", jobs=2,
                          mpirun=[sys.executable, str(launcher)], progress=False, log=lambda s: None)
    assert len(res.done) == 3
    seen = {p.name: json.loads(p.read_text()) for p in meet.glob("seen-*")}
    assert seen == {f"seen-{i}": [] for i in (1, 2, 3)}, seen


def test_python_engine_command(tmp_path):
    r = sweep.RunSpec("s", "run", "/d/in.x", {"kt": "0"}, {}, 1)
    cmd = sweep._command(r, [sweep.PYTHON_ENGINE], "/p.so", "/d", ["mpirun"])
    assert cmd[:3] == [sys.executable, "-m", "granwave.sweep_run"] and "-in" in cmd
