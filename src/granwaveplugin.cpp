/* ----------------------------------------------------------------------
   granwave - plugin registration of all granwave styles
------------------------------------------------------------------------- */

#include "lammpsplugin.h"
#include "version.h"

#include "pair_gran_hooke_stickslip.h"

using namespace LAMMPS_NS;

static Pair *stickslip_creator(LAMMPS *lmp)
{
  return new PairGranwaveHookeStickslip(lmp);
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
}
