/* ----------------------------------------------------------------------
   granwave - bridges of LAMMPS API differences, keyed by the numeric
   LAMMPS_VERSION_NUMBER (yyyymmdd) that our CMake derives from version.h.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_LAMMPS_COMPAT_H
#define GRANWAVE_LAMMPS_COMPAT_H

#ifndef LAMMPS_VERSION_NUMBER
#error "LAMMPS_VERSION_NUMBER must be defined by the build (see cmake/LAMMPSVersion.cmake)"
#endif

#include "comm.h"
#include "compute.h"
#include "fix.h"
#include "modify.h"
#include "neighbor.h"
#include "utils.h"
#if LAMMPS_VERSION_NUMBER < 20220324
#include "neigh_request.h"
#endif

#include <string>
#include <vector>

// Pair::atom2cut() and Pair::radii2cut() (finite-size cutoffs of neighbor
// multi) were removed after 4 Feb 2025; 4 Jul 2026 reads only finitecutflag.
// The build probes the tree's pair.h (CMakeLists.txt); without the probe,
// the versions known to have them are 4 Feb 2025 and earlier.
#ifndef GRANWAVE_PAIR_HAS_RADII2CUT
#if LAMMPS_VERSION_NUMBER <= 20250204
#define GRANWAVE_PAIR_HAS_RADII2CUT 1
#else
#define GRANWAVE_PAIR_HAS_RADII2CUT 0
#endif
#endif

// Modify::get_fix_by_id(), get_fix_by_style(), get_compute_by_id(): probed like the above.
#ifndef GRANWAVE_HAVE_GET_FIX_BY_ID
#define GRANWAVE_HAVE_GET_FIX_BY_ID 0
#endif
#ifndef GRANWAVE_HAVE_GET_COMPUTE_BY_ID
#define GRANWAVE_HAVE_GET_COMPUTE_BY_ID 0
#endif

namespace granwave_compat {

// neighbor->add_request() replaced request()+requests[] in 24 Mar 2022.
// Half list sized by the particle radii (granular), optionally with history.
template <class T>
inline void request_size_list(LAMMPS_NS::Neighbor *neighbor, T *style, int instance, int history)
{
#if LAMMPS_VERSION_NUMBER >= 20220324
  int flags = LAMMPS_NS::NeighConst::REQ_SIZE;
  if (history) flags |= LAMMPS_NS::NeighConst::REQ_HISTORY;
  neighbor->add_request(style, flags);
#else
  int irequest = neighbor->request(style, instance);
  neighbor->requests[irequest]->size = 1;
  if (history) neighbor->requests[irequest]->history = 1;
#endif
}

template <class T> inline void reverse_comm_pair(LAMMPS_NS::Comm *comm, T *pair)
{
#if LAMMPS_VERSION_NUMBER >= 20220324
  comm->reverse_comm(pair);
#else
  comm->reverse_comm_pair(pair);
#endif
}

template <class T> inline void reverse_comm_compute(LAMMPS_NS::Comm *comm, T *compute)
{
#if LAMMPS_VERSION_NUMBER >= 20220324
  comm->reverse_comm(compute);
#else
  comm->reverse_comm_compute(compute);
#endif
}

// Modify::get_fix_by_id() replaces find_fix() + fix[] (deprecated since 2022).
inline LAMMPS_NS::Fix *fix_by_id(LAMMPS_NS::Modify *modify, const std::string &id)
{
#if GRANWAVE_HAVE_GET_FIX_BY_ID
  return modify->get_fix_by_id(id);
#else
  int ifix = modify->find_fix(id);
  return ifix < 0 ? nullptr : modify->fix[ifix];
#endif
}

inline LAMMPS_NS::Compute *compute_by_id(LAMMPS_NS::Modify *modify, const std::string &id)
{
#if GRANWAVE_HAVE_GET_COMPUTE_BY_ID
  return modify->get_compute_by_id(id);
#else
  int icompute = modify->find_compute(id);
  return icompute < 0 ? nullptr : modify->compute[icompute];
#endif
}

// Fixes whose style matches a utils::strmatch() pattern, in input order.
inline std::vector<LAMMPS_NS::Fix *> fixes_by_style(LAMMPS_NS::Modify *modify, const std::string &pattern)
{
#if GRANWAVE_HAVE_GET_FIX_BY_ID
  return modify->get_fix_by_style(pattern);
#else
  std::vector<LAMMPS_NS::Fix *> found;
  for (int i = 0; i < modify->nfix; i++)
    if (LAMMPS_NS::utils::strmatch(modify->fix[i]->style, pattern)) found.push_back(modify->fix[i]);
  return found;
#endif
}

}    // namespace granwave_compat

#endif
