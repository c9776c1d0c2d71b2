"""One sweep run through LAMMPS' Python module: ``python -m granwave.sweep_run -in DECK [lmp args]``.

The arguments are those of the ``lmp`` executable; the deck is read with
``lammps.file``.  Exit status 0 when the deck ran to its end, 1 when LAMMPS
stopped with an error (its message is on stderr).  Under ``mpirun`` every
rank runs this, as with ``lmp`` (mpi4py is not needed: LAMMPS initialises MPI).
"""

import sys


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if "-in" not in args or args.index("-in") + 1 >= len(args):
        print("granwave.sweep_run: usage: python -m granwave.sweep_run -in DECK [lmp arguments]", file=sys.stderr)
        return 2
    i = args.index("-in")
    deck = args[i + 1]
    cmdargs = args[:i] + args[i + 2:]
    try:
        import lammps
    except ImportError as exc:
        print(f"granwave.sweep_run: LAMMPS' Python module is not importable: {exc}", file=sys.stderr)
        return 2
    lmp = lammps.lammps(cmdargs=cmdargs)
    try:
        lmp.file(deck)
    except Exception as exc:  # LAMMPS errors arrive as exceptions when LAMMPS has them enabled
        print(f"granwave.sweep_run: {exc}", file=sys.stderr)
        return 1
    finally:
        lmp.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
