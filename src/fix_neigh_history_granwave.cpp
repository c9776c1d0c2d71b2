/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   The contact history of gran/hooke/stickslip: see fix_neigh_history_granwave.h.
------------------------------------------------------------------------- */

#include "fix_neigh_history_granwave.h"

#include "utils.h"

#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

FixGranwaveNeighHistory::FixGranwaveNeighHistory(LAMMPS *lmp, int narg, char **arg) :
    FixNeighHistory(lmp, narg, arg)
{
  // restart files match per-atom fix data by ID and style
  delete[] style;
  style = utils::strdup("NEIGH_HISTORY");
  if (const char *mutation = std::getenv("GRANWAVE_TEST_HISTORY_MUTATION")) {
    stale_copy = std::strcmp(mutation, "stale_copy") == 0;
    drop_state = std::strcmp(mutation, "drop_state") == 0;
  }
}

void FixGranwaveNeighHistory::pre_exchange()
{
  if (copy_skipped) return;
  FixNeighHistory::pre_exchange();
  pages_ahead = false;
}

void FixGranwaveNeighHistory::write_restart(FILE *fp)
{
  // pre_exchange() communicates: every rank takes the same branch
  int ahead = pages_ahead ? 1 : 0, any = 0;
  MPI_Allreduce(&ahead, &any, 1, MPI_INT, MPI_MAX, world);
  // the base class writes its record as in this LAMMPS version; its copy of
  // the pages (a call of pre_exchange) is skipped when they hold nothing newer
  copy_skipped = !any && !stale_copy;
  FixNeighHistory::write_restart(fp);
  copy_skipped = false;
}

void FixGranwaveNeighHistory::unpack_restart(int nlocal, int nth)
{
  FixNeighHistory::unpack_restart(nlocal, nth);
  if (drop_state)    // the state is the last value of a contact (contact_law.h)
    for (int k = 0; k < npartner[nlocal]; k++) valuepartner[nlocal][dnum * (k + 1) - 1] = 0.0;
}
