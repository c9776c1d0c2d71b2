/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   The wave source (paper section 2.2 B), engine-neutral: the prescribed
   displacement u(tau) of the source layer and the source's clock per time
   step.  fix wave/source of LAMMPS and of LIGGGHTS both use it, so both
   engines move the source identically.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_WAVE_SOURCE_H
#define GRANWAVE_WAVE_SOURCE_H

#include <cmath>
#include <cstring>

namespace granwave {
namespace wave {

  enum Waveform { STEP, RAMP, HALFSINE, RICKER, VELOCITY, UNKNOWN };

  constexpr double RICKER_DELAY = 1.5;    // ricker centre at 1.5/f0: u(0)/A ~ 1e-8

  inline Waveform waveform_named(const char *name)
  {
    static const char *names[] = {"step", "ramp", "halfsine", "ricker", "velocity"};
    for (int w = STEP; w <= VELOCITY; w++)
      if (std::strcmp(name, names[w]) == 0) return static_cast<Waveform>(w);
    return UNKNOWN;
  }

  // ramp, halfsine: a duration T; ricker: a peak frequency f0
  inline bool has_parameter(Waveform w) { return w == RAMP || w == HALFSINE || w == RICKER; }

  // Prescribed displacement u(tau) (length), tau = t - start.
  inline double displacement(int waveform, double a, double param, double tau)
  {
    if (tau <= 0.0) return 0.0;
    switch (waveform) {
      case STEP:
        return a;
      case RAMP:
        return tau < param ? a * tau / param : a;
      case HALFSINE:
        return tau < param ? a * std::sin(M_PI * tau / param) : 0.0;
      case RICKER: {
        if (tau > 2.0 * RICKER_DELAY / param) return 0.0;
        const double s = M_PI * param * (tau - RICKER_DELAY / param);
        return a * (1.0 - 2.0 * s * s) * std::exp(-s * s);
      }
    }
    return 0.0;
  }

  // du/dtau; a step is an instantaneous shift, then held at rest
  inline double displacement_rate(int waveform, double a, double param, double tau)
  {
    if (tau <= 0.0) return 0.0;
    switch (waveform) {
      case RAMP:
        return tau < param ? a / param : 0.0;
      case HALFSINE:
        return tau < param ? a * M_PI / param * std::cos(M_PI * tau / param) : 0.0;
      case RICKER: {
        if (tau > 2.0 * RICKER_DELAY / param) return 0.0;
        const double s = M_PI * param * (tau - RICKER_DELAY / param);
        return a * M_PI * param * std::exp(-s * s) * (4.0 * s * s * s - 6.0 * s);
      }
    }
    return 0.0;
  }

  // The source's own clock and displacement, advanced once per time step.
  struct SourceClock {
    int waveform = STEP;
    double amplitude = 0.0, param = 0.0;
    double elapsed = 0.0;    // tau: time since the waveform started
    double u_last = 0.0;     // displacement applied at the last step
    double du = 0.0;         // displacement increment of this step

    // setup: the displacement and rate at the current tau
    double setup_displacement() { return u_last = displacement(waveform, amplitude, param, elapsed); }
    double rate() const { return displacement_rate(waveform, amplitude, param, elapsed); }

    // initial integrate: advance by dt; returns the new displacement.  Velocity
    // Verlet: the forces of this step see the half-step velocity, which for a
    // prescribed motion is du/dt (a step shift thus stretches the tangential
    // springs by its tangential part).
    double advance(double dt)
    {
      elapsed += dt;
      const double u = displacement(waveform, amplitude, param, elapsed);
      du = u - u_last;
      u_last = u;
      return u;
    }
  };

  // Work -f.dx on one source particle over a step by the trapezoidal rule
  // (exact for linear springs): f_before, f_after along the polarisation.
  inline double step_work(double f_before, double f_after, double du) { return -0.5 * (f_before + f_after) * du; }

}    // namespace wave
}    // namespace granwave

#endif
