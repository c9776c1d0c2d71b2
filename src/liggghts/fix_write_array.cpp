/* ----------------------------------------------------------------------
   granwave - LIGGGHTS 3.8 fix write/array (see fix_write_array.h).
------------------------------------------------------------------------- */

#include "fix_write_array.h"

#include "comm.h"
#include "compute.h"
#include "error.h"
#include "modify.h"
#include "update.h"

#include "granwave_liggghts.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;
using granwave_liggghts::fail;

static const char *STYLE = "fix write/array";

static bool one_double_conversion(const char *f)
{
  const char *p = std::strchr(f, '%');
  if (!p) return false;
  p++;
  while (*p && std::strchr("-+ #0", *p)) p++;
  while (*p >= '0' && *p <= '9') p++;
  if (*p == '.') {
    p++;
    while (*p >= '0' && *p <= '9') p++;
  }
  if (!*p || !std::strchr("eEfFgGaA", *p)) return false;
  return std::strchr(p + 1, '%') == NULL;    // no second conversion (nor %%)
}

FixGranwaveWriteArray::FixGranwaveWriteArray(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), format(" %.12g"), compute(NULL), fp(NULL), last_written(-1)
{
  if (narg < 7) fail(error, FLERR, "{}: expected N c_ID file FILE [format F]", STYLE);
  nevery = granwave_liggghts::integer(error, STYLE, "interval N", arg[3]);
  if (nevery < 1) fail(error, FLERR, "{}: interval N must be >= 1, got '{}'", STYLE, arg[3]);
  if (std::strncmp(arg[4], "c_", 2) != 0 || !arg[4][2])
    fail(error, FLERR, "{}: expected a compute as c_ID, got '{}'", STYLE, arg[4]);
  id_compute = arg[4] + 2;
  std::string file;
  for (int iarg = 5; iarg < narg; iarg += 2) {
    if (iarg + 1 >= narg) fail(error, FLERR, "{}: keyword {} needs a value", STYLE, arg[iarg]);
    if (std::strcmp(arg[iarg], "file") == 0) file = arg[iarg + 1];
    else if (std::strcmp(arg[iarg], "format") == 0) format = arg[iarg + 1];
    else fail(error, FLERR, "{}: unknown keyword '{}' (expected file or format)", STYLE, arg[iarg]);
  }
  if (file.empty()) fail(error, FLERR, "{}: keyword file is required", STYLE);
  // exactly one floating-point conversion: %[flags][width][.precision](e|E|f|F|g|G|a|A)
  if (!one_double_conversion(format.c_str()))
    fail(error, FLERR, "{}: format must hold one floating-point conversion (e.g. \" %.12g\"), got '{}'", STYLE,
         format);
  // rank 0 opens the file; every rank learns whether it could (no rank may
  // wait in error->all alone)
  int opened = 1;
  if (comm->me == 0) {
    fp = std::fopen(file.c_str(), "w");
    opened = fp != NULL;
  }
  MPI_Bcast(&opened, 1, MPI_INT, 0, world);
  if (!opened) fail(error, FLERR, "{}: cannot open file '{}'", STYLE, file);
  const int icompute = modify->find_compute(id_compute.c_str());
  if (icompute < 0) fail(error, FLERR, "{}: compute {} does not exist", STYLE, id_compute);
  compute = modify->compute[icompute];
  if (!compute->array_flag) fail(error, FLERR, "{}: compute {} has no global array", STYLE, id_compute);
  if (fp) {
    std::fprintf(fp, "# Time-averaged data for fix %s\n# TimeStep Number-of-rows\n# Row", id);
    for (int j = 0; j < compute->size_array_cols; j++) std::fprintf(fp, " c_%s[%d]", id_compute.c_str(), j + 1);
    std::fprintf(fp, "\n");
  }
}

FixGranwaveWriteArray::~FixGranwaveWriteArray()
{
  if (fp) std::fclose(fp);
}

int FixGranwaveWriteArray::setmask() { return END_OF_STEP; }

void FixGranwaveWriteArray::init()
{
  const int icompute = modify->find_compute(id_compute.c_str());
  if (icompute < 0) fail(error, FLERR, "{}: compute {} does not exist", STYLE, id_compute);
  compute = modify->compute[icompute];
  // the first output step must have its per-atom virial tallied
  compute->addstep((update->ntimestep / nevery) * nevery + (update->ntimestep % nevery ? nevery : 0));
}

void FixGranwaveWriteArray::setup(int)
{
  if (update->ntimestep % nevery == 0) end_of_step();
}

void FixGranwaveWriteArray::end_of_step()
{
  const bigint step = update->ntimestep;
  if (step == last_written) return;
  if (compute->invoked_array != step) compute->compute_array();
  if (fp) {
    std::fprintf(fp, BIGINT_FORMAT " %d\n", step, compute->size_array_rows);
    for (int i = 0; i < compute->size_array_rows; i++) {
      std::fprintf(fp, "%d", i + 1);
      for (int j = 0; j < compute->size_array_cols; j++) std::fprintf(fp, format.c_str(), compute->array[i][j]);
      std::fprintf(fp, "\n");
    }
    std::fflush(fp);
  }
  last_written = step;
  compute->addstep(step + nevery);    // its per-atom virial is tallied then
}
