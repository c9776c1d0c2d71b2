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
#include <string>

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

  /* The arguments of fix ID group wave/source, for both engines:
       waveform args [polarisation px py pz] [start t0] [the engine's keywords]
     The engine (its glue) gives
       double number(const char *name, const char *text): the value, or its error;
       void fail(const std::string &message): the error (does not return);
       int keyword(int iarg): its own keyword at arg[iarg] read, the next iarg
         (iarg itself: not its keyword);
       const char *keywords: every keyword, for the unknown-keyword error. */
  struct SourceArgs {
    SourceClock clock;                    // waveform, amplitude, param
    double pol[3] = {0.0, 0.0, 1.0};      // unit polarisation
    bool has_start = false;
    double start = 0.0;                   // start time t0 (has_start)
  };

  template <class Engine>
  SourceArgs parse_source(int narg, char **arg, int dimension, const char *style, Engine &engine)
  {
    const std::string s = style;
    SourceArgs out;
    if (narg < 5) engine.fail(s + ": expected a waveform and its arguments");
    const Waveform w = waveform_named(arg[3]);
    if (w == UNKNOWN)
      engine.fail(s + ": unknown waveform '" + arg[3] + "' (expected step, ramp, halfsine, ricker or velocity)");
    out.clock.waveform = w;
    out.clock.amplitude = engine.number(w == VELOCITY ? "velocity V" : "amplitude A", arg[4]);
    int iarg = 5;
    if (has_parameter(w)) {
      const std::string name = w == RICKER ? "a peak frequency f0" : "a duration T";
      if (iarg >= narg) engine.fail(s + ": waveform " + arg[3] + " needs " + name);
      out.clock.param = engine.number(name.c_str(), arg[iarg]);
      if (!(out.clock.param > 0.0)) engine.fail(s + ": " + name + " must be > 0, got '" + arg[iarg] + "'");
      iarg++;
    }
    double *pol = out.pol;
    while (iarg < narg) {
      const std::string key = arg[iarg];
      if (key == "polarisation" || key == "polarization") {
        if (iarg + 4 > narg) engine.fail(s + ": keyword " + key + " needs 3 values");
        for (int k = 0; k < 3; k++) pol[k] = engine.number("a polarisation component", arg[iarg + 1 + k]);
        const double len = std::sqrt(pol[0] * pol[0] + pol[1] * pol[1] + pol[2] * pol[2]);
        if (len == 0.0) engine.fail(s + ": polarisation vector must not be zero");
        if (!std::isfinite(len))
          engine.fail(s + ": polarisation vector too long (its length overflows), got " + arg[iarg + 1] + " " +
                      arg[iarg + 2] + " " + arg[iarg + 3]);
        for (int k = 0; k < 3; k++) pol[k] /= len;
        iarg += 4;
      } else if (key == "start") {
        if (iarg + 2 > narg) engine.fail(s + ": keyword start needs a time");
        out.start = engine.number("start time t0", arg[iarg + 1]);
        out.has_start = true;
        iarg += 2;
      } else {
        const int next = engine.keyword(iarg);
        if (next == iarg)
          engine.fail(s + ": unknown keyword '" + key + "' (expected " + engine.keywords + ")");
        iarg = next;
      }
    }
    if (dimension == 2 && pol[2] != 0.0)
      engine.fail(s + ": polarisation must lie in the x-y plane for a 2d simulation");
    return out;
  }

  // Work -f.dx on one source particle over a step by the trapezoidal rule
  // (exact for linear springs): f_before, f_after along the polarisation.
  inline double step_work(double f_before, double f_after, double du) { return -0.5 * (f_before + f_after) * du; }

  /* The source group, over the engine's per-atom arrays (atoms i < nlocal
     with mask[i] & groupbit).  reference[i]: the reference position (3) and
     the packing's force along pol at the last step (1). */

  constexpr int NPERATOM = 4;

  // rigid motion: x = x_ref + u pol, v = udot pol, no spin; remap(x, xold)
  // is the engine's periodic remap near the old position
  template <class Remap>
  void place_rigid(int nlocal, const int *mask, int groupbit, double *const *reference, double u, double udot,
                   const double *pol, double **x, double **v, double **omega, Remap remap)
  {
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      double xold[3] = {x[i][0], x[i][1], x[i][2]};
      for (int k = 0; k < 3; k++) {
        x[i][k] = reference[i][k] + u * pol[k];
        v[i][k] = udot * pol[k];
      }
      remap(x[i], xold);
      if (omega) omega[i][0] = omega[i][1] = omega[i][2] = 0.0;
    }
  }

  // hold: record the packing's force along pol, zero force and torque;
  // sums[0] += the work of the step (accumulate), sums[1] += the force
  inline void hold(int nlocal, const int *mask, int groupbit, const double *pol, double du, bool accumulate,
                   double **reference, double **f, double **torque, double sums[2])
  {
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      const double fp = f[i][0] * pol[0] + f[i][1] * pol[1] + f[i][2] * pol[2];
      if (accumulate) sums[0] += step_work(reference[i][3], fp, du);
      reference[i][3] = fp;
      sums[1] += fp;
      f[i][0] = f[i][1] = f[i][2] = 0.0;
      if (torque) torque[i][0] = torque[i][1] = torque[i][2] = 0.0;
    }
  }

  // velocity source (paper section 3.1): v += V pol; returns the kinetic
  // energy given (mass x velocity^2 units; rmass per atom or mass per type)
  inline double kick(int nlocal, const int *mask, int groupbit, double velocity, const double *pol,
                     const double *rmass, const double *mass, const int *type, double **v)
  {
    double given = 0.0;
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      const double m = rmass ? rmass[i] : mass[type[i]];
      double v2 = 0.0;
      for (int k = 0; k < 3; k++) {
        const double vold = v[i][k];
        v[i][k] += velocity * pol[k];
        v2 += v[i][k] * v[i][k] - vold * vold;
      }
      given += 0.5 * m * v2;
    }
    return given;
  }

  // the full-step velocity at the end of a step
  inline void set_velocity(int nlocal, const int *mask, int groupbit, double rate, const double *pol, double **v)
  {
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & groupbit)
        for (int k = 0; k < 3; k++) v[i][k] = rate * pol[k];
  }

  // a row in exchange buffers, and in restart buffers (first value: the count)
  inline int pack_row(const double *row, double *buf)
  {
    for (int k = 0; k < NPERATOM; k++) buf[k] = row[k];
    return NPERATOM;
  }
  inline int pack_restart_row(const double *row, double *buf)
  {
    buf[0] = NPERATOM + 1;
    return 1 + pack_row(row, buf + 1);
  }
  // extra: the atom's restart values, nth: this fix's place among them
  inline void unpack_restart_row(const double *extra, int nth, double *row)
  {
    int m = 0;
    for (int i = 0; i < nth; i++) m += static_cast<int>(extra[m]);
    pack_row(extra + m + 1, row);
  }

}    // namespace wave
}    // namespace granwave

#endif
