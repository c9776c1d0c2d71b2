/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   LIGGGHTS 3.8 compute stress/layer: per-layer stress, displacement and
   velocity (paper section 3.1).  The record (columns, sums, rows) is
   src/stress_layer.h, the code of the LAMMPS compute; this file is the
   glue.  Syntax as in LAMMPS (doc/compute_stress_layer.rst).  The stress
   is the pair style's per-atom virial plus m v v: contacts with fix
   wall/gran are not in it.
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS

ComputeStyle(stress/layer,ComputeGranwaveStressLayer)

#else

#ifndef GRANWAVE_LIGGGHTS_COMPUTE_STRESS_LAYER_H
#define GRANWAVE_LIGGGHTS_COMPUTE_STRESS_LAYER_H

#include "compute.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class ComputeGranwaveStressLayer : public Compute {
 public:
  ComputeGranwaveStressLayer(class LAMMPS *, int &, int, char **);
  ~ComputeGranwaveStressLayer();
  void post_create();
  void init();
  void compute_array();
  int pack_reverse_comm(int, int, double *);
  void unpack_reverse_comm(int, int *, double *);
  double memory_usage();

 private:
  int dim;             // layer normal: 0, 1, 2
  double spacing;      // layer distance l0 (length)
  double origin;       // position of layer 0
  int nlayers;
  int stress_flag;     // 0: no per-atom virial asked for, stress columns NaN
  std::string id_store;
  class FixPropertyAtom *store;    // per-atom reference position (3) + set flag (1), kept in restarts
  std::vector<double> local, global;
  double **virial;
  int nmax;
  int warned_outside, warned_layers;
  void sum_virial();
};

}

#endif
#endif
