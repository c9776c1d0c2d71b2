/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   LIGGGHTS 3.8 fix wave/source: excite a plane wave by moving a layer
   (paper section 2.2 B).  The waveforms and the source's clock are
   src/wave_source.h, the code of the LAMMPS fix; this file is the glue.
   Syntax as in LAMMPS (doc/fix_wave_source.rst) without 'guard'.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(wave/source,FixGranwaveWaveSource)

#else

#ifndef GRANWAVE_LIGGGHTS_FIX_WAVE_SOURCE_H
#define GRANWAVE_LIGGGHTS_FIX_WAVE_SOURCE_H

#include "fix.h"
#include "wave_source.h"

namespace LAMMPS_NS {

class FixGranwaveWaveSource : public Fix {
 public:
  FixGranwaveWaveSource(class LAMMPS *, int, char **);
  ~FixGranwaveWaveSource();
  int setmask();
  void init();
  void setup_pre_force(int);
  void setup(int);
  void initial_integrate(int);
  void final_integrate();
  void post_force(int);
  void end_of_step();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  double memory_usage();
  void grow_arrays(int);
  void copy_arrays(int, int, int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();

 private:
  granwave::wave::SourceClock clock;
  double pol[3];       // unit polarisation vector
  double work;         // work done on the packing (energy)
  double force_p;      // force of the packing on the source along pol
  int kicked;          // velocity: initial velocity given
  double **reference;  // per atom: reference position (3), last force along pol (1)

  void place_source(double u, double udot);
  void hold_source(int accumulate);
};

}

#endif
#endif
