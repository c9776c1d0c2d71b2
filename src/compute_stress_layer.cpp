/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   compute stress/layer: per-layer stress, displacement and velocity.
------------------------------------------------------------------------- */

#include "compute_stress_layer.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "bond.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include "granwave_args.h"
#include "granwave_lammps_compat.h"
#include "stress_layer.h"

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

using namespace granwave::layers;

static const char *STYLE = "compute stress/layer";

/* ----------------------------------------------------------------------
   compute ID group stress/layer dim z spacing l0 [origin z0] [nlayers N] [stress yes|no]
------------------------------------------------------------------------- */

ComputeGranwaveStressLayer::ComputeGranwaveStressLayer(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), dim(-1), spacing(0.0), origin(NAN), nlayers(0), store(nullptr),
    virial(nullptr), nmax(0), warned_outside(0), stress_flag(1)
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
      spacing = granwave_args::number(error, STYLE, "spacing", value.c_str());
      if (!(spacing > 0.0)) error->all(FLERR, "{}: spacing must be > 0, got '{}'", STYLE, value);
    } else if (key == "origin") {
      origin = granwave_args::number(error, STYLE, "origin", value.c_str());
    } else if (key == "nlayers") {
      nlayers = granwave_args::integer(error, STYLE, "nlayers", value.c_str());
      if (nlayers < 1 || nlayers > MAX_LAYERS)
        error->all(FLERR, "{}: nlayers must be >= 1 and <= {}, got '{}'", STYLE, MAX_LAYERS, value);
    } else if (key == "stress") {
      if (value == "yes") stress_flag = 1;
      else if (value == "no") stress_flag = 0;
      else error->all(FLERR, "{}: stress must be yes or no, got '{}'", STYLE, value);
    } else {
      error->all(FLERR, "{}: unknown keyword '{}' (expected dim, spacing, origin, nlayers, stress)",
                 STYLE, key);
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
    if (nlayers == 0) {
      const double count = floor((ghi - origin) / spacing + 0.5) + 1.0;    // as a double: no int overflow
      if (count < 1.0) error->all(FLERR, "{}: no layer between origin {} and the group's top {}", STYLE, origin, ghi);
      if (count > MAX_LAYERS)
        error->all(FLERR, "{}: spacing {} gives {} layers from origin {} to the group's top {}, more than {}; give "
                   "nlayers or a larger spacing", STYLE, spacing, count, origin, ghi, MAX_LAYERS);
      nlayers = (int) count;
    }
  }

  array_flag = 1;
  size_array_rows = nlayers;
  size_array_cols = NCOLUMNS;
  extarray = 0;
  memory->create(array, nlayers, NCOLUMNS, "stress/layer:array");
  local.assign((size_t) nlayers * NSUM, 0.0);
  global.assign((size_t) nlayers * NSUM, 0.0);

  // the per-atom virial splits each contact half-half between its particles;
  // stress no: none is asked for (the pair style skips its tally)
  pressatomflag = stress_flag;
  timeflag = 1;
  comm_reverse = stress_flag ? 6 : 0;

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
  memory->destroy(virial);
  if (granwave_compat::fix_by_id(modify, id_store)) modify->delete_fix(id_store);
}

void ComputeGranwaveStressLayer::init()
{
  store = granwave_compat::fix_by_id(modify, id_store);
  if (!store) error->all(FLERR, "{} {}: its internal fix {} was deleted", STYLE, id, id_store);
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   per-atom virial of pair, bond and fixes (as compute stress/atom), ghosts
   summed back to their owners
------------------------------------------------------------------------- */

void ComputeGranwaveStressLayer::sum_virial()
{
  if (update->vflag_atom != update->ntimestep)
    error->all(FLERR, "{} {}: per-atom virial was not tallied on step {}; invoke it through "
               "fix ave/time or thermo output", STYLE, id, update->ntimestep);
  if (atom->nmax > nmax) {
    memory->destroy(virial);
    nmax = atom->nmax;
    memory->create(virial, nmax, 6, "stress/layer:virial");
  }
  const int nlocal = atom->nlocal;
  const int npair = force->newton ? nlocal + atom->nghost : nlocal;
  const int nbond = force->newton_bond ? nlocal + atom->nghost : nlocal;
  const int nrows = MAX(npair, nbond);
  int copied = 0;    // rows set from the pair virial (contiguous [n][6] arrays)
  if (force->pair && force->pair->compute_flag && force->pair->vatom && npair > 0) {
    std::memcpy(virial[0], force->pair->vatom[0], sizeof(double) * 6 * npair);
    copied = npair;
  }
  if (nrows > copied) std::memset(virial[copied], 0, sizeof(double) * 6 * (nrows - copied));
  if (force->bond && force->bond->vatom)
    for (int i = 0; i < nbond; i++)
      for (int k = 0; k < 6; k++) virial[i][k] += force->bond->vatom[i][k];
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *fix = modify->fix[ifix];
    if (fix->virial_peratom_flag && fix->thermo_virial && fix->vatom)
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < 6; k++) virial[i][k] += fix->vatom[i][k];
  }
  if (force->newton) granwave_compat::reverse_comm_compute(comm, this);
}

/* ---------------------------------------------------------------------- */

void ComputeGranwaveStressLayer::compute_array()
{
  invoked_array = update->ntimestep;
  if (stress_flag) sum_virial();

  double **reference = dynamic_cast<GranwaveFixStore *>(store)->astore;
  double **x = atom->x;
  const imageint *image = atom->image;
  const double *prd = domain->prd;
  Domain *const dom = domain;
  // domain->unmap, inlined for an orthogonal box (the constructor refuses triclinic ones)
  auto unmap = [=](int i, double *out) {
    if (dom->triclinic) return dom->unmap(x[i], image[i], out);
    const imageint im = image[i];
    out[0] = x[i][0] + prd[0] * (double) ((int) (im & IMGMASK) - IMGMAX);
    out[1] = x[i][1] + prd[1] * (double) ((int) (im >> IMGBITS & IMGMASK) - IMGMAX);
    out[2] = x[i][2] + prd[2] * (double) ((int) (im >> IMG2BITS) - IMGMAX);
  };
  const int outside = granwave::layers::accumulate(local, atom->nlocal, atom->mask, groupbit, unmap, reference, atom->v,
                                 atom->rmass_flag ? atom->rmass : nullptr, atom->mass, atom->type,
                                 stress_flag ? virial : nullptr, dim, origin, spacing, nlayers, force->mvv2e,
                                 force->nktv2p);
  MPI_Allreduce(local.data(), global.data(), (int) local.size(), MPI_DOUBLE, MPI_SUM, world);
  int alloutside;
  MPI_Allreduce(&outside, &alloutside, 1, MPI_INT, MPI_SUM, world);
  if (alloutside && !warned_outside && comm->me == 0) {
    error->warning(FLERR, "{} {}: {} atoms of group {} lie outside layers 0..{} and are not counted",
                   STYLE, id, alloutside, group->names[igroup], nlayers - 1);
    warned_outside = 1;
  }

  // a spacing that does not fit the packing's layers gives empty or uneven layers
  if (!warned_layers && comm->me == 0) {
    double lo, hi;
    int empty;
    count_range(global, nlayers, lo, hi, empty);
    if (lo != hi)
      error->warning(FLERR,
                     "{} {}: its {} layers hold {} to {} atoms ({} empty): spacing {} and origin {} "
                     "do not fit the layers of the packing, or the group does not fill them",
                     STYLE, id, nlayers, lo, hi, empty, spacing, origin);
  }
  warned_layers = 1;

  const double volume = layer_volume(spacing, domain->prd, dim, domain->dimension);
  fill_rows(array, global, nlayers, origin, spacing, volume, stress_flag);
}

int ComputeGranwaveStressLayer::pack_reverse_comm(int n, int first, double *buf)
{
  return pack_virial(virial, n, first, buf);
}

void ComputeGranwaveStressLayer::unpack_reverse_comm(int n, int *list, double *buf)
{
  unpack_virial(virial, n, list, buf);
}

double ComputeGranwaveStressLayer::memory_usage()
{
  return (double) (nlayers * NCOLUMNS + 2 * local.size() + 6 * nmax) * sizeof(double);
}
