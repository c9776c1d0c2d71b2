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
#include "fix.h"
#include "modify.h"
#include "neighbor.h"
#if LAMMPS_VERSION_NUMBER < 20220324
#include "neigh_request.h"
#endif

#include <string>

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

template <class T> inline void forward_comm_pair(LAMMPS_NS::Comm *comm, T *pair)
{
#if LAMMPS_VERSION_NUMBER >= 20220324
  comm->forward_comm(pair);
#else
  comm->forward_comm_pair(pair);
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

template <class T> inline void forward_comm_fix(LAMMPS_NS::Comm *comm, T *fix)
{
#if LAMMPS_VERSION_NUMBER >= 20220324
  comm->forward_comm(fix);
#else
  comm->forward_comm_fix(fix);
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

inline LAMMPS_NS::Fix *fix_by_id(LAMMPS_NS::Modify *modify, const std::string &id)
{
  int ifix = modify->find_fix(id);
  return ifix < 0 ? nullptr : modify->fix[ifix];
}

}    // namespace granwave_compat

#endif
