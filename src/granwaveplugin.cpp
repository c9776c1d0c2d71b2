/* ----------------------------------------------------------------------
   granwave - plugin registration of all granwave styles
------------------------------------------------------------------------- */

#include "lammpsplugin.h"
#include "version.h"

#include "compute_stress_layer.h"
#include "fix_neigh_history_granwave.h"
#include "fix_wave_source.h"
#include "pair_gran_hertz_stickslip.h"
#include "pair_gran_hooke_stickslip.h"

using namespace LAMMPS_NS;

static Pair *stickslip_creator(LAMMPS *lmp)
{
  return new PairGranwaveHookeStickslip(lmp);
}

static Pair *hertz_stickslip_creator(LAMMPS *lmp)
{
  return new PairGranwaveHertzStickslip(lmp);
}

static Fix *wave_source_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixGranwaveWaveSource(lmp, argc, argv);
}

static Fix *neigh_history_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixGranwaveNeighHistory(lmp, argc, argv);
}

static Compute *stress_layer_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new ComputeGranwaveStressLayer(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = LAMMPS_VERSION;
  plugin.author = "granwave developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "gran/hooke/stickslip";
  plugin.info = "granwave: Mouraille-Luding stick-slip contact law (J. Stat. Mech. 2006 P07023)";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &stickslip_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "gran/hertz/stickslip";
  plugin.info = "granwave: Hertz-Mindlin contacts with Tsuji damping and the Mouraille-Luding stick-slip law";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &hertz_stickslip_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "wave/source";
  plugin.info = "granwave: prescribed displacement or velocity of a source layer";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &wave_source_creator;
  (*register_plugin)(&plugin, lmp);

  // created by gran/hooke/stickslip itself, not by input scripts
  plugin.style = "fix";
  plugin.name = "GRANWAVE/NEIGH_HISTORY";
  plugin.info = "granwave: contact history of gran/hooke/stickslip, exact in write_restart files";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &neigh_history_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "stress/layer";
  plugin.info = "granwave: per-layer stress, displacement and velocity";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &stress_layer_creator;
  (*register_plugin)(&plugin, lmp);
}
