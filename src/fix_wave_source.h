/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   fix wave/source: excite a plane wave by moving a layer (paper section 2.2 B).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_WAVE_SOURCE_H
#define GRANWAVE_FIX_WAVE_SOURCE_H

#include "fix.h"
#include "wave_source.h"

namespace LAMMPS_NS {

class FixGranwaveWaveSource : public Fix {
 public:
  FixGranwaveWaveSource(class LAMMPS *, int, char **);
  ~FixGranwaveWaveSource() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void pre_force(int) override {}
  void initial_integrate(int) override;
  void final_integrate() override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  enum Waveform {
    STEP = granwave::wave::STEP,
    RAMP = granwave::wave::RAMP,
    HALFSINE = granwave::wave::HALFSINE,
    RICKER = granwave::wave::RICKER,
    VELOCITY = granwave::wave::VELOCITY
  };

  // Prescribed displacement u(tau) (length) and its rate, tau = t - start.
  static double displacement(int waveform, double amplitude, double param, double tau);
  static double displacement_rate(int waveform, double amplitude, double param, double tau);

 protected:
  int waveform;
  double amplitude;    // displacement (length), or velocity for VELOCITY
  double param;        // T (time) for ramp/halfsine, f0 (1/time) for ricker
  double pol[3];       // unit polarisation vector
  granwave::wave::SourceClock clock;    // own clock (advanced by dt), u applied, du of the step
  double work;         // work done on the packing (energy)
  double force_p;      // force of the packing on the source along pol
  int kicked;          // VELOCITY: initial velocity given

  // energy-balance guard: every guard_every steps, the packing's energy gained
  // since the run's setup beyond the source's work must stay below
  // guard_tolerance x |work| (+ 1e-6 of the setup energy)
  int guard_every;            // 0: off
  int guard_explicit = 0;    // set by the guard keyword (else the default, which yields)
  double guard_tolerance;
  double energy_setup, work_setup, created;
  char *id_pe;
  class Compute *pe;
  double packing_energy();
  int checked_static = 0;    // static start checked at the first setup
  void check_static_start();

  double **reference;    // per atom: reference position (3) and last force along pol (1)

  double current_time() const;
  void place_source(double u, double udot);
  void hold_source(int accumulate);
};

}    // namespace LAMMPS_NS

#endif
