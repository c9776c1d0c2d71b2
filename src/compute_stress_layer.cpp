/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   compute stress/layer: per-layer stress, displacement and velocity.
------------------------------------------------------------------------- */

#include "compute_stress_layer.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include "granwave_lammps_compat.h"

#if GRANWAVE_HAVE_FIX_STORE_ATOM
#include "fix_store_atom.h"
using GranwaveFixStore = LAMMPS_NS::FixStoreAtom;
#define GRANWAVE_STORE_ARGS "STORE/ATOM 4 0 0 1"
#else
#include "fix_store.h"
using GranwaveFixStore = LAMMPS_NS::FixStore;
#define GRANWAVE_STORE_ARGS "STORE peratom 1 4"
#endif

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

static const char *STYLE = "compute stress/layer";
static const int NSUM = 13;    // count, stress (6), displacement (3), velocity (3)

/* ----------------------------------------------------------------------
   compute ID group stress/layer dim z spacing l0 [origin z0] [nlayers N]
------------------------------------------------------------------------- */

ComputeGranwaveStressLayer::ComputeGranwaveStressLayer(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), dim(-1), spacing(0.0), origin(NAN), nlayers(0), stress_atom(nullptr),
    store(nullptr), warned_outside(0)
{
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "{}: keyword {} needs a value", STYLE, key);
    const std::string value = arg[iarg + 1];
    if (key == "dim") {
      if (value == "x") dim = 0;
      else if (value == "y") dim = 1;
      else if (value == "z") dim = 2;
      else error->all(FLERR, "{}: dim must be x, y or z, got '{}'", STYLE, value);
    } else if (key == "spacing") {
      spacing = utils::numeric(FLERR, value.c_str(), false, lmp);
      if (!(spacing > 0.0)) error->all(FLERR, "{}: spacing must be > 0, got '{}'", STYLE, value);
    } else if (key == "origin") {
      origin = utils::numeric(FLERR, value.c_str(), false, lmp);
    } else if (key == "nlayers") {
      nlayers = utils::inumeric(FLERR, value.c_str(), false, lmp);
      if (nlayers < 1) error->all(FLERR, "{}: nlayers must be >= 1, got '{}'", STYLE, value);
    } else {
      error->all(FLERR, "{}: unknown keyword '{}' (expected dim, spacing, origin, nlayers)", STYLE, key);
    }
  }
  if (dim < 0) error->all(FLERR, "{}: keyword dim is required", STYLE);
  if (spacing <= 0.0) error->all(FLERR, "{}: keyword spacing is required", STYLE);
  if (domain->triclinic) error->all(FLERR, "{} does not support triclinic boxes", STYLE);
  if (dim == 2 && domain->dimension == 2) error->all(FLERR, "{}: dim z in a 2d simulation", STYLE);

  // default layers: from the group's extent along dim now
  if (std::isnan(origin) || nlayers == 0) {
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) {
        lo = MIN(lo, atom->x[i][dim]);
        hi = MAX(hi, atom->x[i][dim]);
      }
    double glo, ghi;
    MPI_Allreduce(&lo, &glo, 1, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(&hi, &ghi, 1, MPI_DOUBLE, MPI_MAX, world);
    if (!std::isfinite(glo)) error->all(FLERR, "{}: group {} is empty", STYLE, group->names[igroup]);
    if (std::isnan(origin)) origin = glo;
    if (nlayers == 0) nlayers = (int) floor((ghi - origin) / spacing + 0.5) + 1;
    if (nlayers < 1) error->all(FLERR, "{}: no layer between origin {} and the group's top {}", STYLE, origin, ghi);
  }

  array_flag = 1;
  size_array_rows = nlayers;
  size_array_cols = NCOLUMNS;
  extarray = 0;
  memory->create(array, nlayers, NCOLUMNS, "stress/layer:array");
  local.assign((size_t) nlayers * NSUM, 0.0);
  global.assign((size_t) nlayers * NSUM, 0.0);

  // per-atom stress (pair, bond, ..., kinetic; each contact split half-half)
  id_stress = std::string(id) + "_GW_STRESS_ATOM";
  stress_atom = modify->add_compute(fmt::format("{} {} stress/atom NULL", id_stress, group->names[igroup]));

  // reference positions, set at the first invocation, kept in restart files
  id_store = std::string(id) + "_GW_STORE";
  store = granwave_compat::fix_by_id(modify, id_store);
  if (!store)
    store = modify->add_fix(fmt::format("{} {} " GRANWAVE_STORE_ARGS, id_store, group->names[igroup]));
  auto fs = dynamic_cast<GranwaveFixStore *>(store);
  if (fs->restart_reset) fs->restart_reset = 0;
  else
    for (int i = 0; i < atom->nlocal; i++) fs->astore[i][3] = 0.0;
}

/* ---------------------------------------------------------------------- */

ComputeGranwaveStressLayer::~ComputeGranwaveStressLayer()
{
  if (copymode) return;
  memory->destroy(array);
  if (modify->find_compute(id_stress) >= 0) modify->delete_compute(id_stress);
  if (granwave_compat::fix_by_id(modify, id_store)) modify->delete_fix(id_store);
}

void ComputeGranwaveStressLayer::init()
{
  stress_atom = nullptr;
  int icompute = modify->find_compute(id_stress);
  if (icompute >= 0) stress_atom = modify->compute[icompute];
  store = granwave_compat::fix_by_id(modify, id_store);
  if (!stress_atom || !store) error->all(FLERR, "{} {}: its internal compute or fix was deleted", STYLE, id);
}

/* ---------------------------------------------------------------------- */

void ComputeGranwaveStressLayer::compute_array()
{
  invoked_array = update->ntimestep;
  if (!(stress_atom->invoked_flag & Compute::INVOKED_PERATOM)) {
    stress_atom->compute_peratom();
    stress_atom->invoked_flag |= Compute::INVOKED_PERATOM;
  }
  double **stress = stress_atom->array_atom;    // -(m v v + virial), pressure*volume
  double **reference = dynamic_cast<GranwaveFixStore *>(store)->astore;
  double **x = atom->x, **v = atom->v;
  const imageint *image = atom->image;
  const int *mask = atom->mask;

  std::fill(local.begin(), local.end(), 0.0);
  int outside = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double unwrapped[3];
    domain->unmap(x[i], image[i], unwrapped);
    if (reference[i][3] == 0.0) {
      for (int k = 0; k < 3; k++) reference[i][k] = unwrapped[k];
      reference[i][3] = 1.0;
    }
    const int layer = (int) floor((reference[i][dim] - origin) / spacing + 0.5);
    if (layer < 0 || layer >= nlayers) {
      outside++;
      continue;
    }
    double *sum = &local[(size_t) NSUM * layer];
    sum[0] += 1.0;
    for (int k = 0; k < 6; k++) sum[1 + k] -= stress[i][k];
    for (int k = 0; k < 3; k++) {
      sum[7 + k] += unwrapped[k] - reference[i][k];
      sum[10 + k] += v[i][k];
    }
  }
  MPI_Allreduce(local.data(), global.data(), (int) local.size(), MPI_DOUBLE, MPI_SUM, world);
  int alloutside;
  MPI_Allreduce(&outside, &alloutside, 1, MPI_INT, MPI_SUM, world);
  if (alloutside && !warned_outside && comm->me == 0) {
    error->warning(FLERR, "{} {}: {} atoms of group {} lie outside layers 0..{} and are not counted",
                   STYLE, id, alloutside, group->names[igroup], nlayers - 1);
    warned_outside = 1;
  }

  // layer volume: cross-section of the box times the layer distance
  double volume = spacing;
  for (int k = 0; k < 3; k++)
    if (k != dim && !(k == 2 && domain->dimension == 2)) volume *= domain->prd[k];

  for (int l = 0; l < nlayers; l++) {
    const double *sum = &global[(size_t) NSUM * l];
    const double count = sum[0];
    array[l][INDEX] = l;
    array[l][POSITION] = origin + l * spacing;
    array[l][COUNT] = count;
    for (int k = 0; k < 6; k++) array[l][SXX + k] = sum[1 + k] / volume;
    for (int k = 0; k < 3; k++) {
      array[l][UX + k] = count > 0 ? sum[7 + k] / count : 0.0;
      array[l][VX + k] = count > 0 ? sum[10 + k] / count : 0.0;
    }
  }
}

double ComputeGranwaveStressLayer::memory_usage()
{
  return (double) (nlayers * NCOLUMNS + 2 * local.size()) * sizeof(double);
}
