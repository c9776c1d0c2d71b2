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
  // the arguments of both engines (stress_layer.h), from iarg: after the style
  // (and LIGGGHTS' own update_on_run_end keyword)
  struct Engine {
    Error *error;
    double number(const char *name, const char *text) { return granwave_liggghts::number(error, STYLE, name, text); }
    int integer(const char *name, const char *text) { return granwave_liggghts::integer(error, STYLE, name, text); }
    void fail(const std::string &message) { granwave_liggghts::fail(error, FLERR, "{}", message); }
  } engine{error};
  LayerArgs args = parse_layers(iarg, narg, arg, domain->triclinic, domain->dimension, STYLE, engine);
  iarg = narg;
  default_layers(args, atom->nlocal, atom->mask, groupbit, atom->x, world, STYLE, group->names[igroup], engine);
  dim = args.dim;
  spacing = args.spacing;
  origin = args.origin;
  nlayers = args.nlayers;
  stress_flag = args.stress ? 1 : 0;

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
