# Sourced by the bench/*.sh runners: bench_env {new|old} prints the path of a
# tools/build.sh environment file whose plugin is built from a clean export of
# the committed HEAD (not from the working tree, which others may be editing),
# or from the working tree itself when GRANWAVE_BENCH_WORKTREE=1.
bench_env() {
  local which=$1 repo sha src
  repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  if [ "${GRANWAVE_BENCH_WORKTREE:-0}" = 1 ]; then
    bash "$repo/tools/build.sh" "$which" | tail -n1
    return
  fi
  sha=$(git -C "$repo" rev-parse --short=12 HEAD)
  src=${TMPDIR:-/tmp}/granwave-bench-src/$sha
  if [ ! -f "$src/.complete" ]; then
    rm -rf "$src" && mkdir -p "$src"
    git -C "$repo" archive HEAD | tar -x -C "$src"
    touch "$src/.complete"
  fi
  echo "[granwave bench] plugin from a clean export of HEAD $sha in $src" >&2
  bash "$src/tools/build.sh" "$which" | tail -n1
}

# bench_exec SCRIPT.py [--lammps new|old] [ARGS...]: run one bench script against one LAMMPS
bench_exec() {
  local script=$1 which=new envfile
  shift
  local args=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --lammps) which=$2; shift 2 ;;
      *) args+=("$1"); shift ;;
    esac
  done
  envfile=$(bench_env "$which")
  # shellcheck disable=SC1090
  source "$envfile"
  exec "$GRANWAVE_VENV/bin/python" "$script" --env "$which=$envfile" "${args[@]}"
}
