/* ----------------------------------------------------------------------
   granwave - LIGGGHTS 3.8 compute stress/layer (see compute_stress_layer.h).
------------------------------------------------------------------------- */

#include "compute_stress_layer.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include "granwave_liggghts.h"
#include "stress_layer.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace granwave::layers;
using granwave_liggghts::fail;

static const char *STYLE = "compute stress/layer";

/* ----------------------------------------------------------------------
   compute ID group stress/layer dim z spacing l0 [origin z0] [nlayers N] [stress yes|no]
------------------------------------------------------------------------- */

ComputeGranwaveStressLayer::ComputeGranwaveStressLayer(LAMMPS *lmp, int &iarg, int narg, char **arg) :
    Compute(lmp, iarg, narg, arg), dim(-1), spacing(0.0), origin(NAN), nlayers(0), stress_flag(1), store(NULL),
    virial(NULL), nmax(0), warned_outside(0), warned_layers(0)
{
  // iarg: after the style (and LIGGGHTS' own update_on_run_end keyword)
  for (; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) fail(error, FLERR, "{}: keyword {} needs a value", STYLE, key);
    const std::string value = arg[iarg + 1];
    if (key == "dim") {
      if (value == "x") dim = 0;
      else if (value == "y") dim = 1;
      else if (value == "z") dim = 2;
      else fail(error, FLERR, "{}: dim must be x, y or z, got '{}'", STYLE, value);
    } else if (key == "spacing") {
      spacing = granwave_liggghts::number(error, STYLE, "spacing", value.c_str());
      if (!(spacing > 0.0)) fail(error, FLERR, "{}: spacing must be > 0, got '{}'", STYLE, value);
    } else if (key == "origin") {
      origin = granwave_liggghts::number(error, STYLE, "origin", value.c_str());
    } else if (key == "nlayers") {
      nlayers = granwave_liggghts::integer(error, STYLE, "nlayers", value.c_str());
      if (nlayers < 1 || nlayers > MAX_LAYERS)
        fail(error, FLERR, "{}: nlayers must be >= 1 and <= {}, got '{}'", STYLE, MAX_LAYERS, value);
    } else if (key == "stress") {
      if (value == "yes") stress_flag = 1;
      else if (value == "no") stress_flag = 0;
      else fail(error, FLERR, "{}: stress must be yes or no, got '{}'", STYLE, value);
    } else {
      fail(error, FLERR, "{}: unknown keyword '{}' (expected dim, spacing, origin, nlayers, stress)", STYLE, key);
    }
  }
  if (dim < 0) fail(error, FLERR, "{}: keyword dim is required", STYLE);
  if (spacing <= 0.0) fail(error, FLERR, "{}: keyword spacing is required", STYLE);
  if (domain->triclinic) fail(error, FLERR, "{} does not support triclinic boxes", STYLE);
  if (dim == 2 && domain->dimension == 2) fail(error, FLERR, "{}: dim z in a 2d simulation", STYLE);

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
    if (!std::isfinite(glo)) fail(error, FLERR, "{}: group {} is empty", STYLE, group->names[igroup]);
    if (std::isnan(origin)) origin = glo;
    if (nlayers == 0) {
      const double count = floor((ghi - origin) / spacing + 0.5) + 1.0;    // as a double: no int overflow
      if (count < 1.0) fail(error, FLERR, "{}: no layer between origin {} and the group's top {}", STYLE, origin, ghi);
      if (count > MAX_LAYERS)
        fail(error, FLERR, "{}: spacing {} gives {} layers from origin {} to the group's top {}, more than {}; give "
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
  pressatomflag = stress_flag;
  timeflag = 1;
  comm_reverse = stress_flag ? 6 : 0;
  id_store = std::string(id) + "_GW_STORE";
}

// reference positions: a fix property/atom (kept in restart files, values 0 until set)
void ComputeGranwaveStressLayer::post_create()
{
  store = static_cast<FixPropertyAtom *>(modify->find_fix_property(id_store.c_str(), "property/atom", "vector", 4, 0, STYLE, false));
  if (store) return;
  std::string name = id_store;
  const char *fixarg[12] = {id_store.c_str(), group->names[igroup], "property/atom", name.c_str(), "vector",
                            "yes", "no", "no", "0", "0", "0", "0"};
  store = modify->add_fix_property_atom(12, const_cast<char **>(fixarg), STYLE);
}

ComputeGranwaveStressLayer::~ComputeGranwaveStressLayer()
{
  memory->destroy(array);
  memory->destroy(virial);
}

void ComputeGranwaveStressLayer::init()
{
  store = static_cast<FixPropertyAtom *>(modify->find_fix_property(id_store.c_str(), "property/atom", "vector", 4, 0, STYLE, false));
  if (!store) fail(error, FLERR, "{} {}: its internal fix {} was deleted", STYLE, id, id_store);
}

// the pair style's per-atom virial, ghosts summed back to their owners
void ComputeGranwaveStressLayer::sum_virial()
{
  if (update->vflag_atom != update->ntimestep)
    fail(error, FLERR, "{} {}: per-atom virial was not tallied on step {}; invoke it through fix write/array "
         "or thermo output", STYLE, id, update->ntimestep);
  if (atom->nmax > nmax) {
    memory->destroy(virial);
    nmax = atom->nmax;
    memory->create(virial, nmax, 6, "stress/layer:virial");
  }
  const int nlocal = atom->nlocal;
  const int npair = force->newton ? nlocal + atom->nghost : nlocal;
  int copied = 0;
  if (force->pair && force->pair->vatom && npair > 0) {
    std::memcpy(virial[0], force->pair->vatom[0], sizeof(double) * 6 * npair);
    copied = npair;
  }
  if (npair > copied) std::memset(virial[copied], 0, sizeof(double) * 6 * (npair - copied));
  if (force->newton) comm->reverse_comm_compute(this);
}

void ComputeGranwaveStressLayer::compute_array()
{
  invoked_array = update->ntimestep;
  if (stress_flag) sum_virial();

  double **x = atom->x;
  const tagint *image = atom->image;
  Domain *const dom = domain;
  auto unmap = [=](int i, double *out) { dom->unmap(x[i], image[i], out); };
  const int outside = granwave::layers::accumulate(local, atom->nlocal, atom->mask, groupbit, unmap, store->array_atom, atom->v,
                                 atom->rmass_flag ? atom->rmass : NULL, atom->mass, atom->type,
                                 stress_flag ? virial : NULL, dim, origin, spacing, nlayers, force->mvv2e,
                                 force->nktv2p);
  MPI_Allreduce(local.data(), global.data(), (int) local.size(), MPI_DOUBLE, MPI_SUM, world);
  int alloutside;
  MPI_Allreduce(&outside, &alloutside, 1, MPI_INT, MPI_SUM, world);
  if (alloutside && !warned_outside && comm->me == 0) {
    error->warning(FLERR, granwave_liggghts::format("{} {}: {} atoms of group {} lie outside layers 0..{} and are "
                                                    "not counted", STYLE, id, alloutside, group->names[igroup],
                                                    nlayers - 1).c_str());
    warned_outside = 1;
  }
  if (!warned_layers && comm->me == 0) {
    double lo, hi;
    int empty;
    count_range(global, nlayers, lo, hi, empty);
    if (lo != hi)
      error->warning(FLERR, granwave_liggghts::format("{} {}: its {} layers hold {} to {} atoms ({} empty): spacing "
                                                      "{} and origin {} do not fit the layers of the packing, or "
                                                      "the group does not fill them", STYLE, id, nlayers, lo, hi,
                                                      empty, spacing, origin).c_str());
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
