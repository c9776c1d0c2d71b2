"""The LAMMPS under test and how the tests of tests/lammps run it.

tools/test.sh sets GRANWAVE_LMP (lmp executable), GRANWAVE_PLUGIN (the
plugin .so) and GRANWAVE_REQUIRE_LAMMPS=1; conftest.py skips these tests
with a reason without them, or fails when GRANWAVE_REQUIRE_LAMMPS=1.

A module of its own, imported by name (`from lammps_run import ...`), not
through conftest: tests/python and tests/liggghts have a conftest.py too, and
`pytest tests` imports all three as the one module name "conftest".

- LMP, PLUGIN, REPO: the executable, the plugin, the repository root.
- RADIUS, DENSITY, MASS, KN: the particles of paper section 2.2.
- run_lammps(), lammps_error(), two_sphere_script(), lammps_version().
"""
import math
import os
import shutil
import subprocess
from pathlib import Path

LMP = os.environ.get("GRANWAVE_LMP")
PLUGIN = os.environ.get("GRANWAVE_PLUGIN")
REQUIRE = os.environ.get("GRANWAVE_REQUIRE_LAMMPS") == "1"
REPO = Path(__file__).resolve().parents[2]

# Paper section 2.2 (Mouraille & Luding 2006): a = 1 mm, rho0 = 2000 kg/m^3, k = 1e5 N/m.
RADIUS = 1e-3
DENSITY = 2000.0
MASS = DENSITY * 4.0 / 3.0 * math.pi * RADIUS**3  # 8.3776e-6 kg
KN = 1e5


def missing_lammps():
    """Why the LAMMPS tests cannot run here (None when they can)."""
    if not LMP or not PLUGIN:
        return "GRANWAVE_LMP/GRANWAVE_PLUGIN not set: run the suite through tools/test.sh"
    if not (Path(LMP).exists() and Path(PLUGIN).exists()):
        return f"LAMMPS {LMP} or plugin {PLUGIN} does not exist"
    try:
        import lammps  # noqa: F401
    except ImportError as exc:
        return f"LAMMPS python module not importable: {exc}"
    return None


def lammps_version():
    """Numeric LAMMPS version (yyyymmdd) of the executable under test."""
    import lammps

    lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
    try:
        return lmp.version()
    finally:
        lmp.close()


class LammpsRunError(RuntimeError):
    def __init__(self, message, output):
        super().__init__(message)
        self.output = output


def run_lammps(script, workdir, nprocs=1, variables=None, timeout=600, check=True, plugin=True, env=None):
    """Run the LAMMPS executable on `script` (text) in `workdir`, under mpirun
    when nprocs > 1, with `env` added to the environment.  Returns the combined
    stdout/stderr text."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    text = (f"plugin load {PLUGIN}\n" if plugin else "") + script
    (workdir / "in.lmp").write_text(text)
    cmd = [LMP, "-in", "in.lmp", "-log", "log.lammps", "-nocite"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if nprocs > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "-np", str(nprocs), "--oversubscribe"] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1", **(env or {}))
    proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True,
                          timeout=timeout)
    out = proc.stdout + proc.stderr
    if check and (proc.returncode != 0 or "ERROR" in out):
        raise LammpsRunError(f"LAMMPS failed (exit {proc.returncode}):\n{out[-3000:]}", out)
    return out


def lammps_error(script, workdir, **kw):
    """Run a script that must fail; return LAMMPS' error line."""
    out = run_lammps(script, workdir, check=False, **kw)
    log = Path(workdir) / "log.lammps"
    if log.exists():    # an MPI_Abort (error->one) can lose the unflushed screen output
        out += "\n" + log.read_text(errors="replace")
    # LAMMPS' own line ("ERROR: ..." or "ERROR on proc N: ..."), not MPI's abort chatter
    lines = [l for l in out.splitlines() if l.startswith("ERROR")]
    lines = lines or [l for l in out.splitlines() if "ERROR" in l]
    assert lines, f"expected a LAMMPS error, got:\n{out[-2000:]}"
    return lines[0]


def two_sphere_script(x2, radius2=RADIUS, coeffs="kn 1e5", v1=(0, 0, 0), v2=(0, 0, 0), dt=4e-7,
                      extra=""):
    """Two spheres on the x axis: sphere 1 at the origin, sphere 2 at x2 (m)."""
    return f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -0.02 0.02 -0.02 0.02 -0.02 0.02
create_box 2 box
create_atoms 1 single 0 0 0
create_atoms 2 single {x2} 0 0
set atom 1 diameter {2 * RADIUS} density {DENSITY}
set atom 2 diameter {2 * radius2} density {DENSITY}
velocity all set 0 0 0
set atom 1 vx {v1[0]} vy {v1[1]} vz {v1[2]}
set atom 2 vx {v2[0]} vy {v2[1]} vz {v2[2]}
pair_style gran/hooke/stickslip
pair_coeff * * {coeffs}
neighbor 0.001 bin
fix integrate all nve/sphere
timestep {dt}
{extra}
"""
