/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   The contact history of gran/hooke/stickslip (tangential springs and
   stick/slip states, eqs. 2-8), with restart files that are exact whichever
   command writes them.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_NEIGH_HISTORY_GRANWAVE_H
#define GRANWAVE_FIX_NEIGH_HISTORY_GRANWAVE_H

#include "fix_neigh_history.h"

namespace LAMMPS_NS {

// During a run the history lives in the neighbour lists' pages; pre_exchange()
// copies it into per-atom arrays, which move with the atoms and are what a
// restart file stores.  The write_restart command first remaps and exchanges
// the atoms and rebuilds the ghosts (pbc, exchange, borders), and then
// FixNeighHistory::write_restart copies the pages once more, through lists
// whose atom indices no longer name the atoms they were built for: springs and
// states are attached to the wrong pairs (measured in
// doc/pair_gran_hooke_stickslip.rst, on restart files; the stock granular
// styles too).  That copy is needed only when the
// pair style has written history since the last copy, and post_run() makes one
// at the end of every run.  So this fix copies only then, as LIGGGHTS 3.8's
// FixContactHistory does with its pair's compute flag.  The style name stays
// NEIGH_HISTORY, so that restart files of earlier versions still match it.
class FixGranwaveNeighHistory : public FixNeighHistory {
 public:
  FixGranwaveNeighHistory(class LAMMPS *, int, char **);
  void pre_exchange() override;
  void write_restart(FILE *) override;
  void unpack_restart(int, int) override;

  // the pair style wrote history into the pages since the last pre_exchange()
  bool pages_ahead = false;

 private:
  bool copy_skipped = false;    // inside write_restart, with nothing to copy
  // Test hook, environment GRANWAVE_TEST_HISTORY_MUTATION: "stale_copy" copies
  // in every write_restart (as FixNeighHistory), "drop_state" reads every
  // stick/slip state from a restart file as sticking.  Tests show with it that
  // the restart checks fail when the history is lost; never set in a real run.
  bool stale_copy = false, drop_state = false;
};

}    // namespace LAMMPS_NS

#endif
