"""Bad input to the LIGGGHTS wave styles (fix wave/source, compute
stress/layer, fix write/array) stops the run with an ERROR that names the
style and the argument, as in LAMMPS (tests/lammps/test_input_errors.py):
never a crash, a hang or a silent default.  The scene is the P-wave packing
(examples/common/fcc_packing.liggghts) with 10 layers, and one bad command."""
import pytest

from liggghts_helpers import REPO

PACKING = REPO / "examples" / "common" / "fcc_packing.liggghts"

# name: (command added after the packing, what the error line must contain)
CASES = {
    "waveform_unknown": ("fix bad source wave/source sine 1e-7", "unknown waveform 'sine'"),
    "amplitude_text": ("fix bad source wave/source step abc", "amplitude A must be a finite number, got 'abc'"),
    "amplitude_inf": ("fix bad source wave/source step inf", "amplitude A must be a finite number, got 'inf'"),
    "ramp_without_T": ("fix bad source wave/source ramp 1e-7", "waveform ramp needs a duration T"),
    "ricker_f0_negative": ("fix bad source wave/source ricker 1e-7 -5", "a peak frequency f0 must be > 0, got '-5'"),
    "polarisation_zero": ("fix bad source wave/source step 1e-7 polarisation 0 0 0",
                          "polarisation vector must not be zero"),
    "polarisation_short": ("fix bad source wave/source step 1e-7 polarisation 1 0",
                           "keyword polarisation needs 3 values"),
    "guard": ("fix bad source wave/source step 1e-7 guard 100", "keyword guard"),
    "keyword_unknown": ("fix bad source wave/source step 1e-7 speed 3", "unknown keyword 'speed'"),
    "amplitude_above_radius": ("fix bad receiver wave/source step 2e-3", "not smaller than the smallest radius"),
    "source_integrated_twice": ("fix bad all nve", "also integrated by fix bad"),
    "layers_no_dim": ("compute bad all stress/layer spacing 1e-3", "keyword dim is required"),
    "layers_dim_w": ("compute bad all stress/layer dim w spacing 1e-3", "dim must be x, y or z, got 'w'"),
    "layers_spacing_negative": ("compute bad all stress/layer dim z spacing -1", "spacing must be > 0, got '-1'"),
    "layers_nlayers_fraction": ("compute bad all stress/layer dim z spacing 1e-3 nlayers 2.5",
                                "nlayers must be an integer"),
    "layers_value_missing": ("compute bad all stress/layer dim z spacing", "keyword spacing needs a value"),
    "layers_keyword_unknown": ("compute bad all stress/layer dim z spacing 1e-3 width 2", "unknown keyword 'width'"),
    "write_no_compute": ("fix bad all write/array 3 c_nosuch file bad.dat", "compute nosuch does not exist"),
    "write_not_a_compute": ("fix bad all write/array 3 layers file bad.dat", "expected a compute as c_ID, got 'layers'"),
    "write_interval_zero": ("fix bad all write/array 0 c_layers file bad.dat", "interval N must be >= 1, got '0'"),
    "write_format_int": ("fix bad all write/array 3 c_layers file bad.dat format %d",
                         "format must hold one floating-point conversion"),
    "write_no_file": ("fix bad all write/array 3 c_layers format %.12g", "keyword file is required"),
    "write_format_string": ("fix bad all write/array 3 c_layers file bad.dat format %s_e",
                            "format must hold one floating-point conversion"),
    "write_format_two": ("fix bad all write/array 3 c_layers file bad.dat format %g%g",
                         "format must hold one floating-point conversion"),
    "write_file_unwritable": ("fix bad all write/array 3 c_layers file /nonexistent/dir/bad.dat",
                              "cannot open file '/nonexistent/dir/bad.dat'"),
    "polarisation_overflow": ("fix bad receiver wave/source step 1e-7 polarisation 1e200 1e200 0",
                              "polarisation vector too long"),
    "layers_nlayers_huge": ("compute bad all stress/layer dim z spacing 1e-3 nlayers 2000000000",
                            "nlayers must be >= 1 and <= 10000000"),
    "layers_spacing_tiny": ("compute bad all stress/layer dim z spacing 1e-300", "spacing 1e-300 gives"),
}
# the style each error must name (fix|compute ID group style), where the bad
# command is not the style that refuses it
REFUSED_BY = {"source_integrated_twice": "wave/source"}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_wave_style_argument_is_refused(liggghts, run, workdir, name):
    command, needle = CASES[name]
    deck = workdir / f"in.{name}"
    # the packing, the bad command, then a run: an accepted command would run
    deck.write_text(f"include {PACKING}\n{command}\nrun 3\n")
    result = run(liggghts, deck, name, variables={"nlayers": 10}, check=False)
    line = result.error_line()
    print(f"{name}: exit {result.returncode}: {line}")
    assert result.returncode != 0
    assert line is not None and needle in line, result.output[-2000:]
    style = REFUSED_BY.get(name, command.split()[3])    # fix|compute ID group style ...
    assert style in line, line


# on 2 ranks too: every rank reaches the error (a rank alone in error->all
# would wait for the others: a hang, caught by the run's timeout)
@pytest.mark.parametrize("name", ["write_file_unwritable", "waveform_unknown", "layers_nlayers_huge"])
def test_bad_wave_style_argument_is_refused_on_two_ranks(liggghts, run, workdir, name):
    command, needle = CASES[name]
    deck = workdir / f"in.{name}"
    deck.write_text(f"include {PACKING}\n{command}\nrun 3\n")
    result = run(liggghts, deck, name, nprocs=2, variables={"nlayers": 10}, check=False, timeout=60)
    line = result.error_line()
    assert result.returncode != 0
    assert line is not None and needle in line, result.output[-2000:]


def test_the_deck_runs_without_the_bad_command(liggghts, run, workdir):
    """The control: the same deck with a harmless command runs, so each case
    above fails on its own command."""
    deck = workdir / "in.good"
    deck.write_text(f"include {PACKING}\nfix good all write/array 3 c_layers file good.dat\nrun 3\n")
    run(liggghts, deck, "good", variables={"nlayers": 10})
    # 3 header lines, then steps 0 and 3: a "step rows" line and 10 layers each
    lines = (workdir / "good.dat").read_text().splitlines()
    assert len(lines) == 3 + 2 * 11 and lines[3] == "0 10" and lines[14] == "3 10"
