"""Command line interface: ``granwave {report,dispersion,speed,stiffness,lattice,synth}``."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import columns as gcol
from . import paper
from .params import layer_spacing

__all__ = ["build_parser", "main"]


def _save_plot(path: str, draw, figsize=None) -> None:
    """Draw into a new Axes with draw(ax) and write the figure to path (Agg, no window)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import figures

    fig, ax = plt.subplots(figsize=figsize)
    draw(ax)
    figures.save(fig, path)


def _columns_arg(text: Optional[str]) -> Optional[Dict[str, Union[int, str]]]:
    """Parse --columns: a JSON object or a path to a JSON file."""
    if text is None:
        return None
    if os.path.isfile(text):
        with open(text, "r", encoding="utf-8") as fh:
            text = fh.read()
    try:
        val = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"--columns is not valid JSON: {exc}") from None
    if not isinstance(val, dict):
        raise argparse.ArgumentTypeError("--columns must be a JSON object {field: column}")
    return val


def _positive(text: str) -> float:
    """A finite number > 0 (a time, a length, a stiffness ...)."""
    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (np.isfinite(val) and val > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return val


def _non_negative(text: str) -> float:
    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (np.isfinite(val) and val >= 0):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return val


def _count_arg(least: int):
    def parse(text: str) -> int:
        try:
            val = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if val < least:
            raise argparse.ArgumentTypeError(f"expected an integer >= {least}, got {text!r}")
        return val
    return parse


def _fraction_arg(text: str) -> float:
    val = _positive(text)
    if val > 1:
        raise argparse.ArgumentTypeError(f"expected a fraction in (0, 1], got {text!r}")
    return val


def _range_arg(text: str) -> Tuple[int, int]:
    try:
        lo, hi = (int(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FIRST:STOP, got {text!r}") from None
    if not 0 <= lo < hi:
        raise argparse.ArgumentTypeError(f"expected 0 <= FIRST < STOP, got {text!r}")
    return lo, hi


def _sign_arg(text: str) -> float:
    try:
        val = float(text)
    except ValueError:
        val = 0.0
    if val not in (1.0, -1.0):
        raise argparse.ArgumentTypeError(f"--sign must be +1 or -1, got {text!r}")
    return val


def _k_range_arg(text: str) -> Tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--k-range: expected K_LO:K_HI in 1/m, got {text!r}") from None
    if not 0 <= lo < hi:
        raise argparse.ArgumentTypeError(f"--k-range: need 0 <= K_LO < K_HI, got {text!r}")
    return lo, hi


def _stress_columns_arg(text: str) -> Tuple[str, ...]:
    """--dump-stress: six comma-separated column names, or a prefix P meaning P[1] .. P[6]."""
    names = tuple(x for x in text.split(",") if x)
    if len(names) == 1:
        return tuple(f"{names[0]}[{i}]" for i in range(1, 7))
    if len(names) != 6:
        raise argparse.ArgumentTypeError(f"--dump-stress: expected 6 column names or one prefix, got {text!r}")
    return names


def _add_dump_options(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("per-atom record (dump custom) instead of layers.dat")
    g.add_argument("--dump", metavar="FILE",
                   help="dump custom file (.gz allowed) with id, positions (xu yu zu, or x y z with ix iy iz) and "
                        "vx vy vz; its atoms are averaged over layers normal to the metadata's direction")
    g.add_argument("--layer-spacing", type=_positive, metavar="L0",
                   help="layer spacing (m) for --dump; default l0 of the metadata")
    g.add_argument("--layer-origin", type=float, metavar="Z0",
                   help="centre of layer 0 (m) for --dump; default the smallest coordinate of the first snapshot")
    g.add_argument("--dump-stress", type=_stress_columns_arg, metavar="COLS",
                   help="the six compute stress/atom columns of the dump: a prefix such as c_sa (c_sa[1] .. c_sa[6]) "
                        "or six comma-separated names; without it the stress is NaN")


def _mass(a: float, rho0: float) -> float:
    return rho0 * 4.0 / 3.0 * np.pi * a**3


def _opt(*flags, **kwargs):
    """One option of a subcommand: argparse's add_argument(*flags, **kwargs)."""
    return flags, kwargs


_COLUMN_HELP = ("field name (run dir) or, for a file, a name of its '# Row' header or the 0-based data column "
                "(Row excluded: 0 is the first column after Row); default ")
_K_RANGE = _opt("--k-range", type=_k_range_arg,
                help="K_LO:K_HI (1/m) of the sine fit (default: the excited band of the spectrum)")
_T_MAX_ONLY = _opt("--t-max", type=_positive, help="use samples with t <= T_MAX (s) only")
_DT = _opt("--dt", type=_positive, help="sample interval (s); default from run.json")
_PATH = _opt("path", help="run directory or layers file")
_RADIUS = _opt("--a", type=_positive, default=paper.RADIUS, help="radius (m), default 1e-3")
_RHO0 = _opt("--rho0", type=_positive, default=paper.MATERIAL_DENSITY, help="material density (kg/m^3)")
_KN = _opt("--kn", type=_positive, default=paper.NORMAL_STIFFNESS, help="normal stiffness (N/m)")

_REPORT_OPTIONS = (
    _opt("run_dir"),
    _opt("--out", help="output directory (default RUN_DIR/report)"),
    _opt("--study", action="append",
         help="sweep tree only: report this study module only (repeatable; see granwave.studies.ORDER)"),
    _opt("--columns", type=_columns_arg, help="JSON object (or file) mapping fields (z, szz, uz, ...) to columns"),
    _opt("--field", choices=("displacement", "velocity", "stress"), default=None,
         help="signal for the 2D FFT (default velocity)"),
    _opt("--layers", type=_range_arg, help="FIRST:STOP layers (0-based) for peak tracking"),
    _opt("--window-fraction", type=_fraction_arg, default=None,
         help="FFT window as fraction (0, 1] of the front's crossing time (default 0.85)"),
    _T_MAX_ONLY,
    _opt("--v-max", type=_positive,
         help="a run on a packing of granwave pack: the fastest signal (m/s) of the record windows "
              "(default: the affine speed or the 5 %% arrivals' linear fit, the larger)"),
    _opt("--sign", type=_sign_arg, default=None,
         help="+1 or -1: sign of the tracked stress pulse (default: that of its leading lobe)"),
    _K_RANGE,
)

_DISPERSION_OPTIONS = (
    _PATH,
    _opt("--column", help=_COLUMN_HELP + "the velocity along the polarisation"),
    _DT,
    _opt("--l0", type=_positive, help="layer spacing (m); default from run.json"),
    _opt("--t-max", type=_positive, help="use samples with t <= T_MAX (s)"),
    _opt("--spacing", choices=("fft", "paper"), default="fft",
         help="d_omega = 2pi/(N dt) (fft, default) or 2pi/((N-1) dt) (paper)"),
    _opt("--phi", type=_positive, default=4.0, help="ridge weight exponent (default 4)"),
    _K_RANGE,
    _opt("--plot", help="write the (k, omega) map to this PNG"),
)

_SPEED_OPTIONS = (
    _PATH,
    _opt("--column", help=_COLUMN_HELP + "the stress of the polarisation"),
    _DT,
    _opt("--z-column", default=None,
         help="file input only: the column of layer centres (m), header name or 0-based data column; "
              "default the column named 'z'"),
    _opt("--layers", type=_range_arg, help="FIRST:STOP candidate layers (0-based)"),
    _T_MAX_ONLY,
    _opt("--sign", type=_sign_arg, default=None,
         help="+1 or -1: sign of the tracked pulse (default: that of its leading lobe)"),
    _opt("--negative", action="store_const", const=-1.0, dest="sign", help="same as --sign -1"),
    _opt("--csv", metavar="DIR", help="write arrivals.csv (per layer) and speed.csv (V(z)) into DIR"),
    _opt("--plot", help="write V(z) to this PNG"),
)

_STIFFNESS_OPTIONS = (
    _opt("--contacts", help="dump local file (default: ideal FCC fabric); needs --rho or --metadata"),
    _opt("--metadata", help="--contacts only: the packing's metadata file (packing.txt of granwave pack): "
                            "its bulk density rho_bulk"),
    _opt("--packing", help="a granwave pack directory: eq. 10 over its contacts (atoms.dump, contacts.dump) "
                           "with each contact's stiffness, law and bulk density from its packing.txt"),
    _opt("--branch", default=None,
         help="the three branch-vector columns r_i - r_j of the dump local, names of its ENTRIES line "
              "or 0-based indices (default dx,dy,dz, the names 'dump_modify colname' gives "
              "compute pair/local dx dy dz); e.g. 1,2,3 for 'c_p[2] c_p[3] c_p[4]'"),
    _opt("--pairs", choices=("once", "twice"), default=None,
         help="--contacts only: contacts listed once per pair (dump local, default) or once per particle"),
    _opt("--volume", type=_positive, help="--contacts only: volume (m^3); default the dump's box volume"),
    _opt("--rho", type=_positive,
         help="bulk density (kg/m^3); default 0.7405 rho0 / (1 - overlap)^3 (FCC); --contacts takes it "
              "or --metadata"),
    _opt("--overlap", type=float, default=None,
         help="ideal FCC only: overlap delta/d of the contacts, d = 2a (1 - overlap) (default 0)"),
    _opt("--a", type=_positive, default=None,
         help="ideal FCC only (the dump's branch vectors give the contacts): particle radius (m), "
              "default 1e-3"),
    _opt("--rho0", type=_positive, default=None, help="material density (kg/m^3) of the default --rho, default 2000"),
    _opt("--kn", type=_positive, default=None, help="normal stiffness (N/m), default 1e5"),
    _opt("--kt", type=_non_negative, default=None, help="tangential stiffness (N/m), default 0"),
    _opt("--direction", action="append", default=None,
         help="propagation direction 'x,y,z' (repeatable; default z, x and (1,1,0))"),
)

_LATTICE_OPTIONS = (
    _RADIUS,
    _RHO0,
    _KN,
    _opt("--kt", type=_non_negative, default=0.0, help="tangential stiffness (N/m)"),
    _opt("--direction", default="0,0,1",
         help="direction 'x,y,z' (default z); along x, y or z the zone edge is pi/l0 of that axis "
              "(l0 = d/sqrt2 along z, d/2 along x, y)"),
    _opt("--overlap", type=float, default=0.0,
         help="overlap delta/d of the contacts, d = 2a (1 - overlap) (default 0)"),
    _opt("--n", type=_count_arg(2), default=11, help="number of k points from 0 to pi/l0 (default 11)"),
    _opt("--check-max", action="store_true", help="also search the Brillouin zone numerically for omega_max (slow)"),
    _opt("--plot", help="write the branches to this PNG"),
)

_SYNTH_OPTIONS = (
    _opt("run_dir"),
    _opt("--layers", type=_count_arg(2), default=200, help="number of layers (default 200)"),
    _opt("--polarisation", choices=("x", "y", "z"), default="z"),
    _RADIUS,
    _RHO0,
    _KN,
    _opt("--steps-per-sample", type=_count_arg(1), default=5,
         help="integration steps per recorded sample (default 5)"),
    _opt("--duration", type=_positive, default=1.0,
         help="run time in units of the front's crossing time (default 1)"),
)

#: The subcommands defined here: (name, help, description, options, takes --dump and its options).
_SUBCOMMANDS = (
    ("report", "markdown report and figures of a run directory or a sweep tree",
     "Analyse RUN_DIR (layers.dat + run.json, or --dump FILE + run.json) and write report.md, report.json, "
     "CSV tables and PNG figures. Given a sweep tree (granwave sweep --out DIR: it holds sweep.json), write "
     "reproduction.md, reproduction.json and figures/ of every study in it.", _REPORT_OPTIONS, True),
    ("dispersion", "2D FFT dispersion relation and sine fit",
     "Dispersion relation of a run directory or of one column of a fix ave/time mode vector file (section 3.4).",
     _DISPERSION_OPTIONS, True),
    ("speed", "first-peak speed tracking", "Peak arrival per layer, V(z) and the linear fit V1 (section 3.3).",
     _SPEED_OPTIONS, True),
    ("stiffness", "stiffness tensor of eq. 10 and wave speeds",
     "Micro-macro stiffness tensor (eq. 10) of the ideal FCC packing or of a dump local contact list, Voigt "
     "matrix and Christoffel wave speeds.", _STIFFNESS_OPTIONS, False),
    ("lattice", "exact Bloch-wave branches of the FCC sphere lattice",
     "Six branches omega(k) with rotations, dt_crit and layer-chain omega0.", _LATTICE_OPTIONS, False),
    ("synth", "write a synthetic run directory (1D layer chain)",
     "Integrate the layer chain (effective spring 2k for P, k for S per particle, section 3.4) and write "
     "layers.dat and run.json.", _SYNTH_OPTIONS, False),
)


def _add_command(sub, name: str, help_text: str, description: str, options, dump: bool) -> None:
    parser = sub.add_parser(name, help=help_text, description=description)
    for flags, kwargs in options:
        parser.add_argument(*flags, **kwargs)
    if dump:
        _add_dump_options(parser)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (kept separate from main for testing and docs): the subcommands of
    _SUBCOMMANDS, then those of granwave.sweep, granwave.pack and granwave.modulus."""
    from . import modulus as gmodulus
    from . import pack as gpack
    from . import sweep as gsweep

    p = argparse.ArgumentParser(
        prog="granwave",
        description="Analysis of sound propagation in granular packings (Mouraille & Luding 2006).",
    )
    p.add_argument("--no-progress", action="store_true", help="never show progress bars")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in _SUBCOMMANDS:
        _add_command(sub, *command)
    for module in (gsweep, gpack, gmodulus):
        module.add_parser(sub)
    return p


def _progress(args) -> bool:
    return not args.no_progress and sys.stderr.isatty()


def _file_column(ave, ref: str, option: str) -> int:
    """Index of a column of a layers file: a name of its '# Row' header, or the 0-based data column."""
    if ref in ave.columns:
        return ave.columns.index(ref)
    listing = ", ".join(f"{i} {c}" for i, c in enumerate(ave.columns))
    if not ref.isdigit():
        raise SystemExit(f"granwave: {option} {ref!r} is neither a header name nor a 0-based data column "
                         f"of the file; its columns: {listing}")
    i = int(ref)
    if i >= len(ave.columns):
        raise SystemExit(f"granwave: {option} {i} is outside the file's {len(ave.columns)} data columns "
                         f"(0-based, Row excluded): {listing}")
    return i


def _with_dt(run, dt: Optional[float]):
    """run with its sample interval replaced by --dt (the times and the metadata's dt)."""
    if dt is None:
        return run
    import dataclasses

    return dataclasses.replace(run, t=np.arange(run.t.size) * dt, meta={**run.meta, "dt": dt})


def _load_series(args, default_kind: str):
    """Return (signal[t, layer], z, dt, l0, RunData or None) for dispersion/speed."""
    from . import io as gio

    if args.dump is not None or os.path.isdir(args.path):
        if getattr(args, "z_column", None) is not None:
            raise SystemExit("granwave: --z-column names a column of a layers file; a run directory has z")
        run = _with_dt(_load_run(args, args.path), args.dt)
        p = run.params
        pol, direction = p.polarisation, p.direction
        default = {"velocity": "v" + pol, "stress": gcol.stress_name(direction, pol)}[default_kind]
        name = args.column or default
        if name not in run.fields:
            raise SystemExit(f"granwave: no field {name!r}; fields: {sorted(run.fields)}")
        x = run.fields[name]
        l0 = getattr(args, "l0", None)
        return x - x[0], run.z, p.dt, p.l0 if l0 is None else l0, run
    ave = gio.read_ave_time_record(args.path, progress=_progress(args), truncated="keep")
    _print_notes(args, ave.notes)
    if args.column is None or args.dt is None:
        raise SystemExit("granwave: a layers file needs --column and --dt (or pass a run directory)")
    col = _file_column(ave, args.column, "--column")
    x = ave.column(col)
    print(f"column           {ave.columns[col]} (data column {col})")
    z = None
    if hasattr(args, "z_column"):
        if args.z_column is None and "z" not in ave.columns:
            raise SystemExit("granwave: a layers file needs --z-column, the column of layer centres (m), "
                             "for speeds in m/s (its header has no column 'z')")
        zc = _file_column(ave, args.z_column or "z", "--z-column")
        z = ave.column(zc)[0]
        print(f"z column         {ave.columns[zc]} (data column {zc})")
    return x - x[0], z, args.dt, getattr(args, "l0", None), None


def _print_notes(args, notes) -> None:
    """What the reader left out of the record (a cut by a kill) or joined, on stderr."""
    for n in notes:
        print(f"granwave {args.command}: {'warning' if n.kind == 'cut' else 'note'}: {n.text}", file=sys.stderr)


def _load_run(args, run_dir: str):
    """RunData of run_dir: from its layers.dat, or from --dump."""
    from .run import load_dump_run, load_run

    if args.dump is None:
        for opt in ("layer_spacing", "layer_origin", "dump_stress"):
            if getattr(args, opt) is not None:
                raise SystemExit(f"granwave: --{opt.replace('_', '-')} needs --dump FILE")
        run = load_run(run_dir, columns=getattr(args, "columns", None), progress=_progress(args))
        _print_notes(args, run.notes)
        return run
    if not os.path.isdir(run_dir):
        raise SystemExit(f"granwave: --dump needs a run directory with run.json or run.txt, got {run_dir!r}")
    if getattr(args, "columns", None) is not None:
        raise SystemExit("granwave: --columns maps layers.dat columns; it does not apply with --dump")
    return load_dump_run(run_dir, args.dump, spacing=args.layer_spacing, origin=args.layer_origin,
                         stress_columns=args.dump_stress)


def _cmd_report(args) -> int:
    from . import analysis as ana, report, sweep

    if sweep.is_tree(args.run_dir):
        from . import reproduction, studies

        given = [opt for opt in ("columns", "field", "layers", "window_fraction", "t_max", "v_max", "sign", "k_range",
                                 "dump",
                                 "layer_spacing", "layer_origin", "dump_stress") if getattr(args, opt) is not None]
        if given:
            raise SystemExit(f"granwave report: {', '.join('--' + g.replace('_', '-') for g in given)}: options of "
                             "one run; a sweep tree's studies analyse their runs as section3.toml says")
        unknown = set(args.study or ()) - set(studies.ORDER)
        if unknown:
            raise SystemExit(f"granwave report: unknown --study {sorted(unknown)}; studies: {studies.ORDER}")
        out = args.out or os.path.join(args.run_dir, "report")
        try:
            files = reproduction.write_tree_report(args.run_dir, out, only=args.study)
        except ValueError as exc:
            raise SystemExit(f"granwave report: {exc}")
        for f in files:
            print(f)
        return 0
    if args.study:
        raise SystemExit("granwave report: --study applies to a sweep tree (a directory with sweep.json)")
    run = _load_run(args, args.run_dir)
    res = ana.analyse_run(run, layers=args.layers, field_kind=args.field or "velocity",
                             window_fraction=0.85 if args.window_fraction is None else args.window_fraction,
                             t_max=args.t_max, sign=args.sign, k_range=args.k_range, v_max=args.v_max,
                             run_dir=args.run_dir)
    for what, why in res.missing:
        print(f"granwave report: not measured: {what}: {why}", file=sys.stderr)
    out = args.out or os.path.join(args.run_dir, "report")
    for f in report.write_report(run, res, out):
        print(f)
    return 0


def _cmd_dispersion(args) -> int:
    from . import dispersion as disp

    x, z, dt, l0, _ = _load_series(args, "velocity")
    if l0 is None:
        raise SystemExit("granwave: --l0 is required for a layers file")
    if args.t_max is not None:
        x = x[: int(np.floor(args.t_max / dt)) + 1]
    spec = disp.spectrum(x, dt, l0, spacing=args.spacing)
    om = disp.ridge(spec, phi=args.phi)
    if args.k_range is None:
        band = disp.excited_band(spec, om)
        k_range, how = band.k_range, f"excited band (ridge amplitude >= {band.threshold} of the strongest at its frequency)"
    else:
        k_range, how = args.k_range, "--k-range"
    fit = disp.fit_sine_both_ridges(spec, om, l0, k_range, phi=args.phi)
    print(f"fft backend      {disp.fft_backend()}")
    print(f"samples          n_t = {x.shape[0]}, n_z = {x.shape[1]}")
    print(f"d_omega          {spec.d_omega:.8g} 1/s ({args.spacing})")
    print(f"d_k              {spec.d_k:.8g} 1/m")
    print(f"fitted k         {fit.k.min():.6g} .. {fit.k.max():.6g} 1/m "
          f"({fit.k.min() * l0 / np.pi:.3f} .. {fit.k.max() * l0 / np.pi:.3f} pi/l0, {fit.k.size} wavenumbers; {how})")
    print(f"omega0           {fit.omega0:.8g} 1/s")
    print(f"ridges           omega0 = {fit.omega0_columns:.8g} 1/s (columns omega_max(k)), "
          f"{fit.omega0_rows:.8g} 1/s (rows k_max(omega)), row weight c^2 = {fit.row_weight:.4g}")
    print(f"V(k->0)          {fit.velocity:.8g} m/s")
    print(f"rms residual     {fit.rms:.4g} 1/s")
    if args.plot:
        _save_plot(args.plot, lambda ax: spec.plot(
            ax=ax, ridge_omega=np.where((spec.k >= fit.k.min()) & (spec.k <= fit.k.max()), om, np.nan), fit=fit,
            omega_range=(0, min(1.3 * fit.omega0, float(spec.omega[-1])))), figsize=(6, 4.5))
        print(args.plot)
    return 0


def _cmd_speed(args) -> int:
    from . import pulse, report, speed

    x, z, dt, l0, run = _load_series(args, "stress")
    if np.all(np.isnan(x)):
        raise ValueError("the tracked column is NaN everywhere (stress recorded with compute "
                         "stress/layer ... stress no?): choose a motion column, e.g. --column uz")
    if run is not None:
        track, t_end = pulse.track_stress_pulse(run, layers=args.layers, t_max=args.t_max, sign=args.sign,
                                                 field_name=args.column)
        print("layers read until the far-end reflection could reach them (as granwave report)")
    else:
        lo, hi = args.layers if args.layers is not None else (0, x.shape[1])
        if hi > x.shape[1]:
            raise SystemExit(f"granwave: --layers {lo}:{hi} outside the file's 0:{x.shape[1]} layers")
        t_last = (x.shape[0] - 1) * dt
        t_end = np.full(x.shape[1], t_last if args.t_max is None else min(t_last, args.t_max))
        tr = speed.track_pulse(x[:, lo:hi], dt, t_end=t_end[lo:hi], sign=args.sign)
        track = speed.PulseTrack(layers=tr.layers + lo, peaks=tr.peaks, sign=tr.sign,
                                 sign_reason=tr.sign_reason, dropped=tuple((j + lo, w) for j, w in tr.dropped))
    sel = track.layers
    zt = z[sel]
    arrival = speed.first_arrival(track.sign * x[:, sel], dt, track.peaks)
    lin = speed.linear_speed(zt, track.peaks.time)
    prof = speed.speed_profile(zt, track.peaks.time)
    print(f"{track.sign_reason}")
    print(f"tracked layers   {sel[0]}..{sel[-1]}" + (f" ({len(track.dropped)} candidate layers not tracked, "
                                                      f"first {track.dropped[0][0]}: {track.dropped[0][1]})"
                                                      if track.dropped else ""))
    print(f"V1 (linear fit)  {lin.velocity:.8g} m/s  (rms {lin.rms:.3g} m)")
    print("layer  z (m)            first peak (s)   first arrival at 1 % (s)")
    for j, zz, tp, ta in zip(sel, zt, track.peaks.time, arrival):
        print(f"{j:<6d} {zz:<16.8g} {tp:<16.8g} {ta:.8g}")
    print("z (m)            V (m/s), centre-weighted over 5 layers")
    for zz, vv in zip(prof.z, prof.speed):
        print(f"{zz:<16.8g} {vv:.6g}")
    if args.csv:
        for f in report.write_speed_csv(args.csv, sel, zt, track.peaks.time, arrival, prof):
            print(f)
    if args.plot:
        _save_plot(args.plot, lambda ax: prof.plot(ax=ax, l0=l0))
        print(args.plot)
    return 0


def _direction(text: str) -> np.ndarray:
    try:
        v = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise SystemExit(f"granwave: bad direction {text!r}, expected 'x,y,z'") from None
    if v.shape != (3,) or not np.any(v):
        raise SystemExit(f"granwave: bad direction {text!r}, expected three numbers not all zero")
    return v


def _contact_distance(args) -> float:
    overlap = 0.0 if args.overlap is None else args.overlap
    if not 0 <= overlap < 1:
        raise SystemExit(f"granwave: --overlap must be in [0, 1), got {overlap!r}")
    return 2 * args.a * (1 - overlap)


def _axis_name(v: np.ndarray) -> str:
    """'x', 'y' or 'z' for a vector along an axis, else the rounded vector."""
    v = np.asarray(v)
    i = int(np.argmax(np.abs(v)))
    r = np.real(v * np.conj(v[i]) / abs(v[i]))  # global phase removed: a Bloch mode is complex
    r = r / np.linalg.norm(r)
    return "xyz"[i] if abs(r[i]) > 1 - 1e-9 else "(" + ", ".join(f"{c:.3f}" for c in r) + ")"


def _cmd_stiffness(args) -> int:
    from . import io as gio
    from . import stiffness as st

    if args.packing:
        # the packing directory gives contacts, stiffnesses and density
        wrong = [opt for opt in ("contacts", "metadata", "branch", "pairs", "volume", "a", "overlap", "rho0", "kn",
                                 "kt") if getattr(args, opt) is not None]
        why = "come(s) from the packing directory of --packing"
    elif args.contacts:
        # the dump's branch vectors are the contacts: the ideal packing's radius and overlap do not enter
        wrong = [opt for opt in ("a", "overlap", "rho0") if getattr(args, opt) is not None]
        why = "describe(s) the ideal FCC packing, not the contacts of --contacts"
    else:
        wrong = [opt for opt in ("branch", "pairs", "volume", "metadata") if getattr(args, opt) is not None]
        why = "apply only with --contacts"
    if wrong:
        raise SystemExit(f"granwave stiffness: {', '.join('--' + o for o in wrong)} {why}")
    if args.rho is not None and args.rho0 is not None:
        raise SystemExit("granwave stiffness: --rho0 sets only the default of --rho; give one of them")
    if args.contacts and (args.rho is None) == (args.metadata is None):
        raise SystemExit("granwave stiffness: --contacts needs the packing's bulk density: give --rho or "
                         "--metadata (its packing.txt), one of them")
    args.kn = paper.NORMAL_STIFFNESS if args.kn is None else args.kn
    args.kt = 0.0 if args.kt is None else args.kt
    args.a = paper.RADIUS if args.a is None else args.a
    args.rho0 = paper.MATERIAL_DENSITY if args.rho0 is None else args.rho0
    args.branch = "dx,dy,dz" if args.branch is None else args.branch
    d = _contact_distance(args)
    rho_fcc = _mass(args.a, args.rho0) / st.fcc_fabric(d).volume
    rho_note = "" if args.rho is not None else " (0.7405 rho0, ideal FCC)"
    if args.packing:
        from . import network
        from .pack import read_metadata

        meta = read_metadata(os.path.join(args.packing, "packing.txt"))
        aff = network.affine_of_packing(args.packing, meta)
        rho = network.bulk_density(meta) if args.rho is None else args.rho
        rho_note = "" if args.rho is not None else " (the packing's total mass / box volume)"
        kt_used = float(meta["kt"]) if network.friction_acts(meta) else 0.0
        print(f"{meta['law']} contacts, kn {meta['kn']}, kt {kt_used:g}"
              + (" at each contact's overlap: (3/2) kn a_c, kt a_c" if meta["law"] == "hertz" else ""))
        C, n_contacts, volume, args.kt = aff.C, aff.contacts, float(meta["lx"]) * float(meta["ly"]) * \
            float(meta["lz"]), kt_used
    elif args.contacts:
        refs = [int(c) if c.isdigit() else c for c in args.branch.split(",")]
        try:
            cl = gio.read_dump_local(args.contacts, columns={"branch": refs, "force": None})
        except ValueError as exc:
            raise ValueError(f"{exc} (--branch {args.branch!r}: the three branch-vector columns, "
                             "names or 0-based indices)") from None
        n, l = st.contacts_from_branch(cl.branch)
        volume = args.volume if args.volume is not None else cl.volume
        pairs = args.pairs or "once"
    else:
        fab = st.fcc_fabric(d)
        n, l, volume = fab.normals, fab.lengths, fab.volume
        pairs = "twice"
    if not args.packing:
        if args.metadata:
            from .network import bulk_density
            from .pack import read_metadata

            rho, rho_note = bulk_density(read_metadata(args.metadata)), f" (bulk density of {args.metadata})"
        else:
            rho = args.rho if args.rho is not None else rho_fcc
        C = st.stiffness_tensor(n, l, args.kn, volume, kt=args.kt, pairs_listed=pairs)
        n_contacts = len(l)
    np.set_printoptions(precision=6, suppress=False, linewidth=120)
    print(f"contacts {n_contacts}, volume {volume:.6g} m^3, density {rho:.6g} kg/m^3{rho_note}")
    print("Voigt matrix (Pa), order xx yy zz yz xz xy (minor-symmetrised):")
    print(st.voigt(C))
    print(f"Cxxxx/Czzzz = {C[0, 0, 0, 0] / C[2, 2, 2, 2]:.6g}  Czxzx/Cyxyx = {C[2, 0, 2, 0] / C[1, 0, 1, 0]:.6g}"
          f"  Czzzz/Czxzx = {C[2, 2, 2, 2] / C[2, 0, 2, 0]:.6g}")
    dirs = args.direction or ["0,0,1", "1,0,0", "1,1,0"]
    for text in dirs:
        tensors = [("eq. 10 as written", C)] + ([("minor-symmetrised", st.symmetrize_minor(C))] if args.kt else [])
        for n_t, (label, T) in enumerate(tensors):
            ws = st.wave_speeds(T, rho, _direction(text))
            sp = ", ".join(f"{v:.6g}" for v in ws.speeds)
            head = f"direction {text:>8}:" if n_t == 0 else f"{'':>19} "
            print(f"{head} speeds {sp} m/s ({label})")
            pols = ", ".join(f"{v:.6g} m/s polarised {_axis_name(ws.polarisations[:, i])}"
                             for i, v in enumerate(ws.speeds))
            print(f"{'':>19}  {pols}")
    return 0


def _cmd_lattice(args) -> int:
    from . import lattice as lat
    from .theory import acoustic_branch

    m = _mass(args.a, args.rho0)
    d = _contact_distance(args)
    e = _direction(args.direction)
    axis = _axis_name(e)
    l0 = layer_spacing(d, "x" if axis in ("x", "y") else "z")  # an oblique direction: the z spacing
    k = np.linspace(0, np.pi / l0, args.n)
    br = lat.branches_along(e, k, args.kn, args.kt, m, args.a, d=d)
    print(f"m = {m:.6g} kg, d = {d:.6g} m, l0 = {l0:.6g} m, k from 0 to pi/l0 = {np.pi / l0:.6g} 1/m "
          f"along {e / np.linalg.norm(e)}" + ("" if axis in "xyz" else " (l0 of the z layers)"))
    print("k (1/m)         omega_1..6 (1/s)")
    for kk, om in zip(k, br.omega):
        print(f"{kk:<15.6g} " + " ".join(f"{w:11.6g}" for w in om))
    # long waves: the three branches with the largest translational part, omega/k at k l0 = 1e-4 pi
    ks = 1e-4 * np.pi / l0
    small = lat.branches_along(e, [ks], args.kn, args.kt, m, args.a, d=d)
    trans = np.sum(np.abs(small.modes[0, :3, :]) ** 2, axis=0)
    acoustic = sorted(np.argsort(trans)[-3:], key=lambda i: -small.omega[0, i])
    print("long-wave speeds " + ", ".join(
        f"{small.omega[0, i] / ks:.6g} m/s polarised {_axis_name(small.modes[0, :3, i])}" for i in acoustic))
    if axis in "xyz":
        edge = []
        for pol in "xyz":
            meta = {"a": args.a, "k": args.kn, "kt": args.kt, "m": m, "l0": l0, "direction": axis, "polarisation": pol}
            w = float(acoustic_branch(meta, np.array([np.pi / l0]))[0])
            edge.append(f"{'P' if pol == axis else 'S'} ({pol}) = {w:.8g} 1/s")
        print(f"zone edge k = pi/l0 along {axis}, acoustic branch: " + ", ".join(edge)
              + (" (along z: the layer chain omega0)" if axis == "z" else " (next-nearest layers couple: no exact sine)"))
    wmax = lat.omega_max_formula(args.kn, args.kt, m)
    print(f"omega_max = {wmax:.8g} 1/s, dt_crit = 2/omega_max = {lat.dt_crit(args.kn, args.kt, m):.6g} s")
    if args.check_max:
        num = lat.omega_max_numeric(args.kn, args.kt, m, args.a, progress=_progress(args))
        print(f"omega_max numeric (12^3 mesh) = {num:.8g} 1/s")
    if args.plot:
        _save_plot(args.plot, lambda ax: br.plot(ax=ax, k_axis=k))
        print(args.plot)
    return 0


def _cmd_synth(args) -> int:
    from . import chain

    m = _mass(args.a, args.rho0)
    l0 = layer_spacing(2 * args.a, "z")
    K = 2 * args.kn if args.polarisation == "z" else args.kn  # per-particle layer coupling, kt = 0
    w = np.sqrt(K / m)
    dt = 0.02 / w
    n_steps = int(args.duration * args.layers / w / dt)
    run = chain.simulate_chain(args.layers, K, m, dt, n_steps, args.steps_per_sample, amplitude=2e-7,
                               progress=_progress(args))
    chain.write_run_dir(args.run_dir, run, l0, args.kn, m, args.a, polarisation=args.polarisation, timestep=dt)
    print(os.path.join(args.run_dir, "layers.dat"))
    return 0


_COMMANDS = {
    "report": _cmd_report,
    "dispersion": _cmd_dispersion,
    "speed": _cmd_speed,
    "stiffness": _cmd_stiffness,
    "lattice": _cmd_lattice,
    "synth": _cmd_synth,
    "sweep": lambda args: __import__("granwave.sweep", fromlist=["command"]).command(args, _progress(args)),
    "pack": lambda args: __import__("granwave.pack", fromlist=["command"]).command(args),
    "modulus": lambda args: __import__("granwave.modulus", fromlist=["command"]).command(args),
}


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``granwave`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except (ValueError, KeyError, OSError) as exc:
        print(f"granwave {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
