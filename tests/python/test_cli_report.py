"""Command line interface and the run report on a synthetic layer-chain run."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from granwave import chain, cli, report

SUBCOMMANDS = ["report", "dispersion", "speed", "stiffness", "lattice", "synth"]


@pytest.mark.parametrize("cmd", [[]] + [[c] for c in SUBCOMMANDS])
def test_help(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(cmd + ["--help"])
    assert exc.value.code == 0
    assert "usage: granwave" in capsys.readouterr().out


def test_python_dash_m():
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.dirname(__file__), "..", "..", "python"))
    out = subprocess.run([sys.executable, "-m", "granwave", "stiffness"], check=True, env=env,
                         capture_output=True, text=True).stdout
    # eq. 10 ideal FCC: the three ratios of section 3.3 and Vpz = 218.51 m/s
    assert "Cxxxx/Czzzz = 1.25  Czxzx/Cyxyx = 2  Czzzz/Czxzx = 2" in out
    assert "speeds 218.51, 154.51, 154.51 m/s" in out


@pytest.fixture(scope="module")
def p_run(tmp_path_factory, request):
    # small P-wave layer chain with the paper's particle: K = 2k per particle, 80 layers
    a, k = 1e-3, 1e5
    m = 2000 * 4 / 3 * np.pi * a**3
    K = 2 * k
    w = np.sqrt(K / m)
    dt = 0.02 / w
    run = chain.simulate_chain(80, K, m, dt, int(80 / w / dt), sample_every=5, amplitude=2e-7)
    d = tmp_path_factory.mktemp("prun")
    chain.write_run_dir(str(d), run, 2 * a / np.sqrt(2), k, m, a, timestep=dt)
    return d


def test_report_end_to_end(p_run, tmp_path):
    out = tmp_path / "rep"
    assert cli.main(["--no-progress", "report", str(p_run), "--out", str(out)]) == 0
    for name in ("report.md", "signals.png", "speed.png", "dispersion.png"):
        assert (out / name).stat().st_size > 0
    # the tracked layers' times as CSV, one row per layer (header + rows)
    res = report.analyse_run(report.load_run(str(p_run)))
    assert len((out / "arrivals.csv").read_text().splitlines()) == 1 + res.layers.size
    assert len((out / "speed.csv").read_text().splitlines()) == 1 + res.profile.speed.size
    text = (out / "report.md").read_text()
    assert "| quantity | measured | theory |" in text
    # paper parameters: the paper column is filled with its numbers (section 3.4)
    assert "309132" in text and "218.59" in text


def test_report_numbers(p_run):
    run = report.load_run(str(p_run))
    res = report.analyse_run(run)
    wP = 2 * np.sqrt(2e5 / run.meta["m"])  # exact layer-chain omega0 = 309019 1/s
    assert res.theory.omega0 == pytest.approx(wP, rel=1e-12)
    # 80 layers give a coarser (k, omega) grid than the 200-layer test: 0.5 % tolerance
    # (the ridge per k scatters by ~2 % of omega0 with d_omega = 2 pi / t_max here)
    assert res.fit.omega0 == pytest.approx(wP, rel=5e-3)
    # Vp1 of a short chain is below V(k->0) = 218.51 m/s (the pulse accelerates, section 3.3),
    # by at most ~5 % near the source (paper figure 4: 208 m/s at z = 20 l0)
    assert 0.95 * 218.51 < res.linear.velocity < 218.51


def test_report_column_mapping(p_run, tmp_path):
    # the same run with the columns permuted and a mapping by column name gives the same result
    src = p_run / "layers.dat"
    lines = src.read_text().splitlines()
    perm = list(range(15))[::-1]  # reversed data columns
    out = []
    for line in lines:
        if line.startswith("# Row"):
            names = line.split()[2:]
            out.append("# Row " + " ".join(names[i] for i in perm))
        elif line.startswith("#") or len(line.split()) == 2:
            out.append(line)
        else:
            f = line.split()
            out.append(f[0] + " " + " ".join(f[1:][i] for i in perm))
    d = tmp_path / "perm"
    d.mkdir()
    (d / "layers.dat").write_text("\n".join(out) + "\n")
    meta = json.loads((p_run / "run.json").read_text())
    names = ["c_layer", "c_z", "c_count"] + [f"c_s[{i}]" for i in range(1, 7)] + \
            [f"c_u[{i}]" for i in range(1, 4)] + [f"c_v[{i}]" for i in range(1, 4)]
    meta["columns"] = dict(zip(report.DEFAULT_LAYER_COLUMNS, names))
    (d / "run.json").write_text(json.dumps(meta))
    a = report.analyse_run(report.load_run(str(p_run)))
    b = report.analyse_run(report.load_run(str(d)))
    assert b.fit.omega0 == a.fit.omega0 and b.linear.velocity == a.linear.velocity


def test_report_bad_metadata(p_run, tmp_path, capsys):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "layers.dat").write_text((p_run / "layers.dat").read_text())
    meta = json.loads((p_run / "run.json").read_text())
    del meta["l0"]
    (d / "run.json").write_text(json.dumps(meta))
    assert cli.main(["report", str(d)]) == 2
    assert "missing key(s) ['l0']" in capsys.readouterr().err


def test_dispersion_and_speed_commands(p_run, capsys, tmp_path):
    png = tmp_path / "map.png"
    assert cli.main(["--no-progress", "dispersion", str(p_run), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "omega0" in out and png.stat().st_size > 0
    speed_png = tmp_path / "speed.png"
    assert cli.main(["--no-progress", "speed", str(p_run), "--plot", str(speed_png)]) == 0
    assert "V1 (linear fit)" in capsys.readouterr().out and speed_png.stat().st_size > 0
    lattice_png = tmp_path / "lattice.png"
    assert cli.main(["--no-progress", "lattice", "--plot", str(lattice_png)]) == 0
    assert "dt_crit" in capsys.readouterr().out and lattice_png.stat().st_size > 0


def test_lattice_command(capsys):
    assert cli.main(["lattice", "--n", "3"]) == 0
    out = capsys.readouterr().out
    # kt = 0: omega_max^2 = 8 kn/m, dt_crit = 2/omega_max = 6.4721e-6 s for the paper's particle
    assert "omega_max = 309019.36 1/s" in out
    assert "dt_crit = 2/omega_max = 6.47209e-06 s" in out


def test_stiffness_from_dump_local(tmp_path, capsys):
    # the ideal FCC contacts of one particle as a dump local (pairs listed once: 6 of 12)
    from granwave.lattice import fcc_neighbour_offsets

    d = 2e-3
    off = fcc_neighbour_offsets(d)[::2]
    rows = "\n".join(f"{i} {x:.17g} {y:.17g} {z:.17g}" for i, (x, y, z) in enumerate(off))
    vol = d**3 / np.sqrt(2)
    text = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n6\nITEM: BOX BOUNDS pp pp pp\n"
            f"0 {vol:.17g}\n0 1\n0 1\nITEM: ENTRIES c_p[1] c_p[2] c_p[3] c_p[4]\n{rows}\n")
    p = tmp_path / "c.local"
    p.write_text(text)
    rho = 2000 * np.pi / (3 * np.sqrt(2))
    assert cli.main(["stiffness", "--contacts", str(p), "--branch", "1,2,3", "--rho", repr(rho)]) == 0
    out = capsys.readouterr().out
    assert "Cxxxx/Czzzz = 1.25" in out and "speeds 218.51, 154.51, 154.51 m/s" in out


@pytest.mark.parametrize("direction, pol", [("z", "z"), ("z", "x"), ("x", "x"), ("x", "y"), ("x", "z")])
@pytest.mark.parametrize("kt_over_kn", [0.0, 0.5])
def test_theory_long_waves_match_continuum(direction, pol, kt_over_kn):
    # long waves of the exact lattice = Christoffel speeds of the minor-symmetrised eq. 10
    # tensor in every direction (rotations relax its antisymmetric part; for kt = 0 the tensor is
    # already symmetric). k l0 = pi 1e-4: dispersion correction (k l0)^2/24 ~ 4e-9, tolerance 1e-6.
    a, k = 1e-3, 1e5
    m = 2000 * 4 / 3 * np.pi * a**3
    l0 = 2 * a / np.sqrt(2) if direction == "z" else a  # layer spacing d/sqrt2 along z, d/2 along x
    meta = {"a": a, "k": k, "kt": kt_over_kn * k, "m": m, "l0": l0, "direction": direction, "polarisation": pol}
    th = report.theory(meta, n_k=3)
    assert th.v_long == pytest.approx(th.v_continuum_sym, rel=1e-6)
    if kt_over_kn == 0:
        # section 3.3: Vpz = 218.51, Vsz = 154.51; Cxxxx = 1.25 Czzzz; Cyxyx = Czxzx / 2
        vpz = 2 * a * np.sqrt(k / m)
        expect = {("z", "z"): vpz, ("z", "x"): vpz / np.sqrt(2), ("x", "x"): vpz * np.sqrt(1.25),
                  ("x", "y"): vpz / 2, ("x", "z"): vpz / np.sqrt(2)}[(direction, pol)]
        assert th.v_continuum == pytest.approx(expect, rel=1e-12)


def test_bad_columns_option_is_a_usage_error(p_run, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["report", str(p_run), "--columns", "{not json"])
    assert exc.value.code == 2
    assert "--columns is not valid JSON" in capsys.readouterr().err


def test_run_txt_metadata(p_run, tmp_path):
    # run.txt: 'key value' lines as written by a LAMMPS 'print ... file' (examples/p_wave)
    meta = json.loads((p_run / "run.json").read_text())
    d = tmp_path / "txt"
    d.mkdir()
    (d / "layers.dat").write_text((p_run / "layers.dat").read_text())
    lines = [f"{key} {meta[key]!r}" if isinstance(meta[key], float) else f"{key} {meta[key]}"
             for key in ("dt", "l0", "direction", "polarisation", "k", "m", "a", "n_layers", "z_source")]
    (d / "run.txt").write_text("\n".join(lines + ["kt 0", "waveform step"]) + "\n")
    run = report.load_run(str(d))
    assert run.meta["waveform"] == "step" and run.meta["n_layers"] == 80
    assert run.meta["dt"] == meta["dt"]  # repr round-trips floats exactly
    (d / "run.txt").write_text("dt\n")
    with pytest.raises(ValueError, match=r"run.txt, line 1: expected 'key value'"):
        report.load_run(str(d))


def test_theory_uses_precompressed_contact_distance():
    # examples/common/fcc_packing.lmp: contacts at d_c = d (1 - 1e-3), l0 = d_c/sqrt(2);
    # Vpz = d_c sqrt(k/m) (eq. 10 with l = d_c), 0.1 % below the paper's 218.51 m/s
    a, k = 1e-3, 1e5
    m = 2000 * 4 / 3 * np.pi * a**3
    dc = 2 * a * (1 - 1e-3)
    meta = {"a": a, "k": k, "m": m, "l0": dc / np.sqrt(2), "direction": "z", "polarisation": "z"}
    th = report.theory(meta, n_k=3)
    assert th.v_continuum == pytest.approx(dc * np.sqrt(k / m), rel=1e-12)
    assert th.v_long == pytest.approx(dc * np.sqrt(k / m), rel=1e-6)
    assert th.omega0 == pytest.approx(2 * np.sqrt(2 * k / m), rel=1e-12)  # independent of d


def test_run_without_stress_gives_clear_errors_and_motion_still_works(p_run, tmp_path, capsys):
    # compute stress/layer ... stress no writes NaN stress columns (data columns 4-9)
    d = tmp_path / "nostress"
    shutil.copytree(p_run, d)
    lines = []
    for line in (d / "layers.dat").read_text().splitlines():
        t = line.split()
        if not line.startswith("#") and len(t) == 16:
            t[4:10] = ["nan"] * 6
            line = " ".join(t)
        lines.append(line)
    (d / "layers.dat").write_text("\n".join(lines) + "\n")
    # the report still writes what the motion gives (the dispersion) and says what is missing and why
    assert cli.main(["--no-progress", "report", str(d), "--out", str(tmp_path / "rep")]) == 0
    assert "stress is NaN everywhere" in capsys.readouterr().err
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "- peak tracking (Vp1, V(z), wavelengths): the layer stress is NaN everywhere" in text
    assert "| omega0 P sine fit, spacing fft (1/s) | not measured" not in text
    assert not (tmp_path / "rep" / "speed.png").exists()
    assert cli.main(["--no-progress", "speed", str(d)]) == 2
    assert "--column uz" in capsys.readouterr().err
    # the motion alone: the same speed as from the full run's displacement
    assert cli.main(["--no-progress", "speed", str(d), "--column", "uz"]) == 0
    nostress = capsys.readouterr().out
    assert cli.main(["--no-progress", "speed", str(p_run), "--column", "uz"]) == 0
    assert nostress == capsys.readouterr().out
    assert cli.main(["--no-progress", "dispersion", str(d)]) == 0


def test_missing_metadata_names_both_files(p_run, tmp_path, capsys):
    d = tmp_path / "nometa"
    d.mkdir()
    (d / "layers.dat").write_text((p_run / "layers.dat").read_text())
    assert cli.main(["report", str(d)]) == 2
    err = capsys.readouterr().err
    assert str(d / "run.json") in err and str(d / "run.txt") in err


@pytest.mark.parametrize("drop", [["waveform"], ["amplitude"], ["waveform", "amplitude"]])
def test_front_speed_line_says_what_is_missing(p_run, drop):
    run = report.load_run(str(p_run))
    meta = dict(run.meta, waveform="step", amplitude=2e-7)
    for key in drop:
        del meta[key]
    run = report.RunData(run.t, run.z, run.fields, meta)
    line = report.front_line(run, report.analyse_run(run))
    assert line.startswith("Front speed: not measured, the metadata has no ")
    assert all(repr(key) in line for key in drop)


def _line(out, start):
    return next(line for line in out.splitlines() if line.startswith(start))


@pytest.mark.parametrize("direction, axis", [("0,0,1", "z"), ("1,0,0", "x")])
def test_lattice_command_follows_direction_and_overlap(direction, axis, capsys):
    # the report's theory for the same packing (contact distance d = 2a (1 - overlap)) is the reference
    a, k, overlap = 1e-3, 1e5, 1e-3
    m = 2000 * 4 / 3 * np.pi * a**3
    dc = 2 * a * (1 - overlap)
    l0 = dc / np.sqrt(2) if axis == "z" else dc / 2
    assert cli.main(["lattice", "--n", "3", "--direction", direction, "--overlap", repr(overlap)]) == 0
    out = capsys.readouterr().out
    th = report.theory({"a": a, "k": k, "m": m, "l0": l0, "direction": axis, "polarisation": axis}, n_k=3)
    # printed with 6 significant digits: rel 5e-6
    p_speed = float(_line(out, "long-wave speeds").split()[2])
    assert p_speed == pytest.approx(th.v_long, rel=5e-6)
    assert f"long-wave speeds {p_speed:.6g} m/s polarised {axis}," in out
    edge = _line(out, "zone edge")
    assert f"along {axis}" in edge and f"P ({axis}) = {th.omega0:.8g} 1/s" in edge
    if axis == "x":
        # the P branch at the x zone edge is not the z layer chain's omega0 = 2 sqrt(2 k/m)
        assert f"P (x) = {2 * np.sqrt(2 * k / m):.8g}" not in edge


def test_stiffness_labels_polarisations_and_takes_overlap(capsys):
    a, k, overlap = 1e-3, 1e5, 1e-3
    m = 2000 * 4 / 3 * np.pi * a**3
    assert cli.main(["stiffness", "--overlap", repr(overlap), "--direction", "0,0,1"]) == 0
    out = capsys.readouterr().out
    # eq. 10 for contacts at d_c: Vpz = d_c sqrt(k/m), Vsz = Vpz/sqrt2 for either in-plane polarisation
    vp = 2 * a * (1 - overlap) * np.sqrt(k / m)
    assert f"{vp:.6g} m/s polarised z" in out
    assert out.count(f"{vp / np.sqrt(2):.6g} m/s polarised") == 2


def test_stiffness_contacts_default_density_and_branch_error(tmp_path, capsys):
    from granwave.lattice import fcc_neighbour_offsets

    d = 2e-3
    off = fcc_neighbour_offsets(d)[::2]
    rows = "\n".join(f"{i} {x:.17g} {y:.17g} {z:.17g}" for i, (x, y, z) in enumerate(off))
    vol = d**3 / np.sqrt(2)
    p = tmp_path / "c.local"
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n6\nITEM: BOX BOUNDS pp pp pp\n"
                 f"0 {vol:.17g}\n0 1\n0 1\nITEM: ENTRIES c_p[1] c_p[2] c_p[3] c_p[4]\n{rows}\n")
    # --rho defaults to 0.7405 rho0 as --help says: the ideal FCC speeds of section 3.3
    assert cli.main(["stiffness", "--contacts", str(p), "--branch", "1,2,3"]) == 0
    assert "speeds 218.51, 154.51, 154.51 m/s" in capsys.readouterr().out
    assert cli.main(["stiffness", "--contacts", str(p)]) == 2
    assert "--branch 'dx,dy,dz'" in capsys.readouterr().err
