/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   compute stress/layer: per-layer stress, displacement and velocity
   (paper section 3.1: the wave recorded layer by layer).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_COMPUTE_STRESS_LAYER_H
#define GRANWAVE_COMPUTE_STRESS_LAYER_H

#include "compute.h"
#include "stress_layer.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class ComputeGranwaveStressLayer : public Compute {
 public:
  ComputeGranwaveStressLayer(class LAMMPS *, int, char **);
  ~ComputeGranwaveStressLayer() override;
  void init() override;
  void compute_array() override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 protected:
  int dim;             // layer normal: 0, 1, 2
  double spacing;      // layer distance l0 (length)
  double origin;       // position of layer 0
  int nlayers;
  std::string id_store;
  class Fix *store;    // per-atom reference position (3) + set flag (1), kept in restarts
  std::vector<double> local, global;
  double **virial;    // per-atom virial (owned + ghost), energy
  int nmax;
  int warned_outside;
  int warned_layers = 0;    // layer counts checked at the first invocation
  int stress_flag;    // 0: no per-atom virial asked for, stress columns NaN
  void sum_virial();
};

}    // namespace LAMMPS_NS

#endif
