"""Layer means of per-atom dump custom records (granwave.layers), and the report on a dump."""

import gzip
import json
import shutil

import numpy as np
import pytest

from granwave import chain, cli, io as gio, layers, report

EPS = np.finfo(float).eps
A, KN = 1e-3, 1e5                      # paper particle (section 2.2)
M = 2000 * 4 / 3 * np.pi * A**3
D = 2 * A
L0 = D / np.sqrt(2)                    # layer spacing along z of the square-layer FCC packing


def _lattice(n_layers, nx, ny):
    """Atom sites of square x-y layers (spacing d, odd layers shifted by (d/2, d/2)) at z = l l0,
    and the layer of each site: the packing of examples/common/fcc_packing.lmp."""
    sites, member = [], []
    for l in range(n_layers):
        off = 0.5 * D * (l % 2)
        for i in range(nx):
            for j in range(ny):
                sites.append((i * D + off, j * D + off, l * L0))
                member.append(l)
    return np.array(sites), np.array(member)


def write_dump(path, steps, pos, vel, box, extra=None, style="image", rng=None):
    """A dump custom file of positions pos[t, atom, 3] (unwrapped, m) and velocities; x and y periodic.

    style: "image" (x y z ix iy iz), "unwrapped" (xu yu zu) or "wrapped" (x y z only).
    Rows are shuffled per snapshot when rng is given; ids are 1 + a permutation of the atoms."""
    n = pos.shape[1]
    ids = 1 + (rng.permutation(n) if rng is not None else np.arange(n))
    names = {"image": "x y z ix iy iz", "unwrapped": "xu yu zu", "wrapped": "x y z"}[style]
    extra = extra or {}
    head = f"id type {names} vx vy vz" + "".join(" " + k for k in extra)
    length = box[:, 1] - box[:, 0]
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "wt") as fh:
        for it, step in enumerate(steps):
            fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp ff\n")
            fh.write("".join(f"{lo!r} {hi!r}\n" for lo, hi in box))
            fh.write(f"ITEM: ATOMS {head}\n")
            order = rng.permutation(n) if rng is not None else range(n)
            for a in order:
                x = pos[it, a].copy()
                img = np.zeros(3, dtype=int)
                if style != "unwrapped":
                    img[:2] = np.floor((x[:2] - box[:2, 0]) / length[:2]).astype(int)
                    x[:2] -= img[:2] * length[:2]
                cols = [f"{c!r}" for c in x] + ([f"{i}" for i in img] if style == "image" else [])
                cols += [f"{c!r}" for c in vel[it, a]] + [f"{extra[k][it, a]!r}" for k in extra]
                fh.write(f"{ids[a]} 1 " + " ".join(cols) + "\n")
    return ids


@pytest.fixture(scope="module")
def s_wave_atoms():
    """12 layers of 2x2 atoms moved by an x-polarised Ricker chain plus per-atom noise (seeded),
    so layer means differ from any single atom and atoms at x = 0 cross the periodic boundary."""
    rng = np.random.default_rng(7)
    n_layers, nx, ny = 12, 2, 2
    sites, member = _lattice(n_layers, nx, ny)
    w = np.sqrt(KN / M)
    r = chain.simulate_chain(n_layers, KN, M, 0.02 / w, 600, sample_every=20, amplitude=2e-7,
                             waveform="ricker", param=0.3 * 2 * w / (2 * np.pi))
    nt = r.t.size
    u = np.zeros((nt, sites.shape[0], 3))
    u[:, :, 0] = r.displacement[:, member]
    u += 0.3 * 2e-7 * rng.standard_normal(u.shape)   # not zero-mean per layer
    v = np.zeros_like(u)
    v[:, :, 0] = r.velocity[:, member]
    v += 1e-3 * rng.standard_normal(v.shape)
    box = np.array([[0.0, nx * D], [0.0, ny * D], [-0.5 * L0, (n_layers - 0.5) * L0]])
    stress = {f"c_sa[{i}]": rng.standard_normal((nt, sites.shape[0])) for i in range(1, 7)}
    return dict(pos=sites + u, vel=v, member=member, box=box, steps=20 * np.arange(nt), stress=stress,
                n_layers=n_layers, rng=rng)


def _expected(s):
    """Layer means by an explicit loop over each layer's atoms (members known from the construction)."""
    pos, vel, member = s["pos"], s["vel"], s["member"]
    nt = pos.shape[0]
    du = np.empty((nt, s["n_layers"], 3))
    dv = np.empty_like(du)
    sig = np.empty((nt, s["n_layers"], 6))
    volume = L0 * (s["box"][0, 1] - s["box"][0, 0]) * (s["box"][1, 1] - s["box"][1, 0])
    for l in range(s["n_layers"]):
        atoms = [a for a in range(member.size) if member[a] == l]
        du[:, l] = np.mean(pos[:, atoms] - pos[0, atoms], axis=1)
        dv[:, l] = np.mean(vel[:, atoms], axis=1)
        for c in range(6):
            # compute stress/atom is -(stress x volume): layer stress = -sum / (l0 Lx Ly)
            sig[:, l, c] = -np.sum(s["stress"][f"c_sa[{c + 1}]"][:, atoms], axis=1) / volume
    return du, dv, sig


@pytest.mark.parametrize("style, name", [("image", "d.dump"), ("unwrapped", "d.dump"), ("image", "d.dump.gz")])
def test_layer_means_of_a_shuffled_dump(s_wave_atoms, tmp_path, style, name):
    s = s_wave_atoms
    # the noise takes atoms at x = 0 below the periodic boundary: their wrapped x is near Lx
    assert np.any(s["pos"][:, :, 0] < 0)
    path = tmp_path / name
    write_dump(path, s["steps"], s["pos"], s["vel"], s["box"], extra=s["stress"], style=style, rng=s["rng"])
    rec = layers.read_dump_layers(str(path), "z", L0, origin=0.0,
                                  stress_columns=[f"c_sa[{i}]" for i in range(1, 7)])
    du, dv, sig = _expected(s)
    assert rec.count.tolist() == [4] * s["n_layers"]
    # layer l at origin + l spacing (compute stress/layer), exact for origin 0
    np.testing.assert_array_equal(rec.z, np.arange(s["n_layers"]) * L0)
    np.testing.assert_array_equal(rec.timesteps, s["steps"])
    # 17-digit positions are exact doubles; unwrapping (x + ix Lx) and u = r - r_ref each round
    # at eps times the largest coordinate (z up to 11.5 l0)
    scale = float(np.max(np.abs(s["box"])))
    np.testing.assert_allclose(rec.displacement, du, rtol=0, atol=8 * EPS * scale)
    # sums of 4 exact values of either sign, in another order: 3 additions, each rounding at eps
    # of a partial sum <= 4 max|value|, then / 4 (velocity) or / V_l (stress)
    np.testing.assert_allclose(rec.velocity, dv, rtol=0, atol=4 * EPS * np.max(np.abs(s["vel"])))
    s_max = max(np.max(np.abs(c)) for c in s["stress"].values())
    volume = L0 * (s["box"][0, 1] - s["box"][0, 0]) * (s["box"][1, 1] - s["box"][1, 0])
    np.testing.assert_allclose(rec.stress, sig, rtol=0, atol=4 * 4 * EPS * s_max / volume)


def test_default_origin_and_layer_count_as_the_compute(s_wave_atoms, tmp_path):
    s = s_wave_atoms
    path = tmp_path / "d.dump"
    write_dump(path, s["steps"][:3], s["pos"][:3], s["vel"][:3], s["box"])
    rec = layers.read_dump_layers(str(path), "z", L0)
    # compute stress/layer without origin/nlayers: the smallest coordinate, layers up to the largest
    z_ref = s["pos"][0, :, 2]
    assert rec.origin == z_ref.min()
    assert rec.z.size == int(np.floor((z_ref.max() - z_ref.min()) / L0 + 0.5)) + 1 == s["n_layers"]
    # no stress columns: NaN, as compute stress/layer ... stress no
    assert np.all(np.isnan(rec.stress))
    # fewer layers than atoms: the outer atoms are not counted
    rec6 = layers.read_dump_layers(str(path), "z", L0, origin=0.0, n_layers=6)
    assert rec6.count.tolist() == [4] * 6


def test_wrapped_positions_crossing_the_boundary_are_an_error(s_wave_atoms, tmp_path):
    s = s_wave_atoms
    path = tmp_path / "wrapped.dump"
    write_dump(path, s["steps"], s["pos"], s["vel"], s["box"], style="wrapped")
    with pytest.raises(ValueError, match=r"wrapped.dump, line \d+: atom \d+ jumps by .* periodic x axis.*ix iy iz"):
        layers.read_dump_layers(str(path), "z", L0, origin=0.0)


def test_layer_index_is_floor_plus_half():
    # floor((ref - origin)/spacing + 1/2): the layer boundaries lie half a spacing from the centres
    ref = np.array([-0.5, -0.49, 0.49, 0.5, 1.49, 2.5]) * 2.0 + 1.0
    assert layers.layer_index(ref, 2.0, 1.0).tolist() == [0, 0, 0, 1, 1, 3]
    with pytest.raises(ValueError, match="spacing must be positive"):
        layers.layer_index(ref, 0.0, 0.0)


def test_dump_errors_name_the_file(tmp_path):
    p = tmp_path / "bad.dump"
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y z\n1 0 0 0\n")
    with pytest.raises(ValueError, match=r"bad.dump, line 10: truncated file: snapshot at line 1 announces 2 atoms"):
        list(gio.iter_dump_custom(str(p)))
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS type x y z\n1 0 0 0\n")
    with pytest.raises(ValueError, match="no 'id' column"):
        list(gio.iter_dump_custom(str(p)))
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id vx\n1 0\n")
    with pytest.raises(ValueError, match=r"bad.dump, line 1: no x position \(xu, xsu, x or xs\)"):
        layers.read_dump_layers(str(p), "z", 1.0)


# --- the report on a dump: the same numbers as from layers.dat -------------------------------

@pytest.fixture(scope="module")
def p_wave_dump(tmp_path_factory):
    """A P-wave chain of 60 layers written twice: as layers.dat (granwave.chain) and as a dump of
    2 atoms per layer moving with their layer, with compute stress/atom columns that give the
    same layer stress."""
    d = tmp_path_factory.mktemp("pdump")
    n, K = 60, 2 * KN
    w = np.sqrt(K / M)
    dt = 0.02 / w
    r = chain.simulate_chain(n, K, M, dt, int(1.2 * n / w / dt), sample_every=10, amplitude=2e-7)
    ref_dir = d / "layers"
    chain.write_run_dir(str(ref_dir), r, L0, KN, M, A, timestep=dt, extra={"waveform": "step", "amplitude": 2e-7})
    sites, member = _lattice(n, 2, 1)
    sites[:, 2] += L0                                       # write_run_dir puts mass j at z = (j + 1) l0
    nt = r.t.size
    pos = np.repeat(sites[None], nt, axis=0)
    pos[:, :, 2] += r.displacement[:, member]
    vel = np.zeros_like(pos)
    vel[:, :, 2] = r.velocity[:, member]
    box = np.array([[0.0, 2 * D], [0.0, D], [0.5 * L0, (n + 0.5) * L0]])
    # layers.dat: szz = 1e3 Pa + force/(2a)^2 (write_run_dir); per atom -(szz V_l)/2
    szz = 1.0e3 + r.force / D**2
    volume = L0 * 2 * D * D
    stress = {f"c_sa[{i}]": np.zeros((nt, member.size)) for i in range(1, 7)}
    stress["c_sa[3]"] = -szz[:, member] * volume / 2
    dump_dir = d / "dump"
    dump_dir.mkdir()
    shutil.copy(ref_dir / "run.json", dump_dir / "run.json")
    steps = np.rint(r.t / dt).astype(int)
    write_dump(dump_dir / "atoms.dump", steps, pos, vel, box, extra=stress, rng=np.random.default_rng(3))
    return ref_dir, dump_dir


def test_report_on_a_dump_matches_the_layers_file(p_wave_dump, tmp_path, capsys):
    ref_dir, dump_dir = p_wave_dump
    assert cli.main(["--no-progress", "report", str(ref_dir), "--out", str(tmp_path / "a")]) == 0
    assert cli.main(["--no-progress", "report", str(dump_dir), "--dump", str(dump_dir / "atoms.dump"),
                     "--dump-stress", "c_sa", "--out", str(tmp_path / "b")]) == 0
    capsys.readouterr()
    a = {q["name"]: q for q in json.loads((tmp_path / "a" / "report.json").read_text())["quantities"]}
    b = {q["name"]: q for q in json.loads((tmp_path / "b" / "report.json").read_text())["quantities"]}
    assert set(a) == set(b)
    for name in a:
        # layers.dat holds 12 significant digits, the dump 17: the signals differ by ~5e-13 relative
        # and the peak times, ridge and fits are smooth functions of them
        assert b[name]["measured"] == pytest.approx(a[name]["measured"], rel=1e-9), name
    # the motion alone (no --dump-stress): the dispersion is measured, the tracking says why not
    assert cli.main(["--no-progress", "report", str(dump_dir), "--dump", str(dump_dir / "atoms.dump"),
                     "--out", str(tmp_path / "c")]) == 0
    assert "stress is NaN everywhere" in capsys.readouterr().err
    c = {q["name"]: q for q in json.loads((tmp_path / "c" / "report.json").read_text())["quantities"]}
    assert c["omega0_fft"]["measured"] == pytest.approx(a["omega0_fft"]["measured"], rel=1e-9)
    assert c["V1_vs_long_wave"]["measured"] is None


def _value(out, start):
    line = next(x for x in out.splitlines() if x.startswith(start))
    return float(line[len(start):].split()[0])


def test_speed_and_dispersion_on_a_dump(p_wave_dump, capsys):
    ref_dir, dump_dir = p_wave_dump
    dump = ["--dump", str(dump_dir / "atoms.dump")]
    for cmd, start, extra, dump_extra in (("speed", "V1 (linear fit)", [], ["--dump-stress", "c_sa"]),
                                          ("speed", "V1 (linear fit)", ["--column", "uz"], []),
                                          ("dispersion", "omega0", [], [])):
        assert cli.main(["--no-progress", cmd, str(ref_dir)] + extra) == 0
        want = _value(capsys.readouterr().out, start)
        assert cli.main(["--no-progress", cmd, str(dump_dir)] + dump + dump_extra + extra) == 0
        # printed with 8 significant digits; the inputs differ by ~5e-13 (12 vs 17 digits)
        assert _value(capsys.readouterr().out, start) == pytest.approx(want, rel=1e-7)


def test_dump_options_need_a_dump_and_a_consistent_spacing(p_wave_dump, capsys):
    ref_dir, dump_dir = p_wave_dump
    with pytest.raises(SystemExit, match="--layer-spacing needs --dump FILE"):
        cli.main(["report", str(ref_dir), "--layer-spacing", "1e-3"])
    assert cli.main(["report", str(dump_dir), "--dump", str(dump_dir / "atoms.dump"),
                     "--layer-spacing", repr(1.01 * L0)]) == 2
    assert "differs from l0" in capsys.readouterr().err
