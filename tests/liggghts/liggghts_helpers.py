"""Helpers of the LIGGGHTS checks (tests/liggghts): running an engine on a
deck with a timeout, the thermo table of its output, the scene of in.smoke,
the linear spring-dashpot and a head-on contact measured step by step.

(Its own module name: tests/lammps has a helpers.py and a lammps_run.py, and
all test directories may be collected in one pytest session.)
"""
import math
import os
import re
import shutil
import signal
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

REQUIRE = os.environ.get("GRANWAVE_REQUIRE_LIGGGHTS") == "1"

# The longest run of these tests is a wave run of test_wave.py: 120 layers of 16
# spheres for 2,700 steps, about 5e6 sphere-steps, a few seconds at LIGGGHTS'
# 0.4 us per sphere-step (doc/performance.md, "LIGGGHTS 3.8"); the two-sphere
# decks (600 or 8,000 steps) take well under a second.  A run that takes this
# long hangs (e.g. an MPI rank waiting for a dead one).
RUN_TIMEOUT = 120


def unavailable(reason):
    """Skip the calling test, or fail it under GRANWAVE_REQUIRE_LIGGGHTS=1."""
    if REQUIRE:
        pytest.fail(f"GRANWAVE_REQUIRE_LIGGGHTS=1 but {reason}", pytrace=False)
    pytest.skip(reason)


def _executable(var, what, tool):
    value = os.environ.get(var)
    if not value:
        unavailable(f"{var} not set ({what}): source the env file {tool} prints, "
                    "or run bash tools/test.sh")
    path = Path(value)
    if not (path.is_file() and os.access(path, os.X_OK)):
        unavailable(f"{var}={value} is not an executable file")
    return path


def liggghts_executable():
    """GRANWAVE_LIGGGHTS: LIGGGHTS with granwave's 'tangential stickslip'."""
    return _executable("GRANWAVE_LIGGGHTS", "LIGGGHTS with 'tangential stickslip'",
                       "tools/liggghts.sh")


def lammps_and_plugin():
    """(GRANWAVE_LMP, GRANWAVE_PLUGIN): LAMMPS and the granwave plugin."""
    lmp = _executable("GRANWAVE_LMP", "LAMMPS executable", "tools/build.sh")
    plugin = os.environ.get("GRANWAVE_PLUGIN")
    if not plugin:
        unavailable("GRANWAVE_PLUGIN not set (the granwave LAMMPS plugin): source the env "
                    "file tools/build.sh prints, or run bash tools/test.sh")
    if not Path(plugin).is_file():
        unavailable(f"GRANWAVE_PLUGIN={plugin}: no such file")
    return lmp, Path(plugin)


@dataclass
class Run:
    """One finished engine run: exit code and screen output (stdout + stderr)."""

    cmd: list
    returncode: int
    output: str

    def error_line(self):
        """The engine's first 'ERROR' line (not MPI's abort chatter), or None."""
        for line in self.output.splitlines():
            if line.startswith("ERROR"):
                return line
        return None


def run_engine(program, deck, name, *, cwd, nprocs=1, variables=None, timeout=RUN_TIMEOUT,
               check=True):
    """Run `program -in deck -var ...` in `cwd` (on `nprocs` MPI ranks when > 1),
    screen output to cwd/out.<name>, log to cwd/log.<name>.

    check=True: the run must end with exit code 0 and no ERROR line, else the
    test fails with the output's tail.  A run longer than `timeout` seconds
    is killed (with its MPI ranks: own process group) and the test fails."""
    cwd = Path(cwd)
    cwd.mkdir(parents=True, exist_ok=True)
    cmd = [str(program), "-in", str(deck), "-log", f"log.{name}"]
    for key, value in (variables or {}).items():
        cmd += ["-var", key, str(value)]
    if nprocs > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "-np", str(nprocs), "--oversubscribe"] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")
    # errors="replace": LIGGGHTS may print stray non-UTF-8 bytes after an
    # ERROR line (seen after the "Could not locate a fix/property" errors)
    with open(cwd / f"out.{name}", "w+", encoding="utf-8", errors="replace") as out:
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            pytest.fail(f"run {name} timed out after {timeout} s: {' '.join(cmd)} (in {cwd})",
                        pytrace=False)
        out.seek(0)
        text = out.read()
    run = Run(cmd, rc, text)
    if check and (rc != 0 or run.error_line()):
        tail = "\n".join(text.splitlines()[-15:])
        pytest.fail(f"run {name} failed (exit {rc}): {' '.join(cmd)} (in {cwd})\n{tail}",
                    pytrace=False)
    return run


def thermo(text):
    """The last thermo table of a LAMMPS or LIGGGHTS screen output as
    {column: array}; LAMMPS' 'v_' prefix of variables is dropped, so both
    engines give the same names (granwave.logs)."""
    from granwave import logs

    return logs.thermo(text, strip_v=True)


def deck_number(text, pattern):
    """The number the regular expression's group 1 picks from a deck's text."""
    found = re.search(pattern, text, re.MULTILINE)
    assert found, f"deck has no line matching {pattern!r}"
    return float(found.group(1))


@dataclass
class Scene:
    """The head-on collision of in.smoke: two equal spheres on the x axis."""

    radius: float
    density: float
    kn: float
    gamman: float       # gamma0, absolute damping (kg/s), the deck's default
    dt: float
    v0: float           # each sphere's initial speed; they approach at 2 v0
    steps: int

    @property
    def mass(self):
        return self.density * 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def meff(self):
        return self.mass / 2

    @classmethod
    def from_deck(cls, path=HERE / "in.smoke"):
        text = Path(path).read_text()
        return cls(radius=deck_number(text, r"^set\s+atom 1\*2 diameter (\S+)") / 2,
                   density=deck_number(text, r"^set\s+atom 1\*2 diameter \S+ density (\S+)"),
                   kn=deck_number(text, r"property/global kn peratomtypepair 1 (\S+)"),
                   gamman=deck_number(text, r"^variable\s+gamman index (\S+)"),
                   dt=deck_number(text, r"^timestep\s+(\S+)"),
                   v0=deck_number(text, r"^velocity\s+left set (\S+)"),
                   steps=int(deck_number(text, r"^run\s+(\d+)")))


@dataclass
class Dashpot:
    """Linear spring-dashpot (paper eq. 1): m_ij x'' = -k x - gamma0 x'."""

    k: float
    meff: float
    gamma0: float

    @property
    def omega0(self):
        return math.sqrt(self.k / self.meff)

    @property
    def eta(self):
        return self.gamma0 / (2 * self.meff)

    @property
    def omega(self):
        return math.sqrt(self.k / self.meff - self.eta**2)

    @property
    def duration(self):
        return math.pi / self.omega

    @property
    def restitution(self):
        return math.exp(-self.eta * self.duration)


def roundoff_vrel(scene, n_contact, xmax):
    """Largest difference of the relative velocity that round-off alone can make
    between two runs of the same law (another engine, another rank count, a
    tangential model that adds a zero force in another order).

    Outside the contact both runs do the same IEEE operations on the same
    numbers (x += dt v, no force): no difference.  In each of the n_contact
    steps of the contact the runs may round differently: the positions
    (|x| <= xmax) by up to ulp(xmax), which the spring turns into a velocity
    error of at most omega0 ulp(xmax) in the oscillator's energy norm
    (sqrt(v^2 + omega0^2 x^2)), and the overlap and force from them
    (subtraction, square, square root, product: <= 4 ulp(xmax) of overlap),
    a kick of 4 kn ulp(xmax) dt/m.  The spring-dashpot does not amplify an
    error in that norm (the dashpot only damps it), so the differences add up
    at most linearly; the relative velocity takes those of both spheres."""
    ulp = math.ulp(xmax)
    omega0 = math.sqrt(scene.kn / scene.meff)
    return 2 * n_contact * ulp * (omega0 + 4 * scene.kn * scene.dt / scene.mass)


@dataclass
class Contact:
    """A head-on contact measured from positions and velocities printed every step."""

    first: int          # first step with overlap
    last: int           # last step with overlap
    u_in: float         # approach speed before the contact (> 0)
    u_out: float        # separation speed after it (> 0)
    phase_in: float     # overlap at `first` in units of u_in dt: the part of that step in contact
    phase_out: float    # overlap at `last` in units of u_out dt
    xmax: float         # largest |x| of the run

    @property
    def steps(self):
        return self.last - self.first + 1

    @property
    def restitution(self):
        return self.u_out / self.u_in


def measure_contact(table, scene):
    """The contact of the two spheres in a thermo table printed every step
    (columns Step x1 x2 vx1 vx2, sphere 1 on the left)."""
    step = table["Step"]
    assert np.all(np.diff(step) == 1) and step[-1] == scene.steps, \
        f"thermo must be printed every step up to {scene.steps}"
    overlap = 2 * scene.radius - (table["x2"] - table["x1"])
    vrel = table["vx1"] - table["vx2"]          # approach speed, > 0 before the contact
    inside = np.nonzero(overlap > 0)[0]
    assert inside.size, "the spheres never touched"
    first, last = inside[0], inside[-1]
    assert inside.size == last - first + 1, "more than one contact"
    assert last + 1 < len(step), "the contact has not ended by the last step"
    u_in, u_out = vrel[0], -vrel[-1]
    return Contact(first=int(step[first]), last=int(step[last]), u_in=u_in, u_out=u_out,
                   phase_in=overlap[first] / (u_in * scene.dt),
                   phase_out=overlap[last] / (u_out * scene.dt),
                   xmax=float(np.max(np.abs(np.concatenate([table["x1"], table["x2"]])))))
