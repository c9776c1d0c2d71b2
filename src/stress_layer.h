/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   The per-layer record of the wave (paper section 3.1), engine-neutral:
   columns, per-layer sums and their reduction to stress, mean displacement
   and mean velocity.  compute stress/layer of LAMMPS and of LIGGGHTS both
   use it, so both engines write the same record.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_STRESS_LAYER_H
#define GRANWAVE_STRESS_LAYER_H

#include <mpi.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

namespace granwave {
namespace layers {

  // the record, one row per layer (granwave.columns reads the same layout)
  enum Column { INDEX, POSITION, COUNT, SXX, SYY, SZZ, SXY, SXZ, SYZ, UX, UY, UZ, VX, VY, VZ, NCOLUMNS };

  // at most this many layers: the record and its sums take 41 doubles per
  // layer (3.3 GB here), and the sums' count must fit an int for MPI
  constexpr int MAX_LAYERS = 10000000;

  // per-layer sums, reduced over ranks: count, stress (6), displacement (3), velocity (3)
  enum Sum { SUM_COUNT = 0, SUM_STRESS = 1, SUM_DISPLACEMENT = 7, SUM_VELOCITY = 10, NSUM = 13 };

  /* The arguments of compute ID group stress/layer, for both engines, from arg[iarg]:
       dim x|y|z spacing l0 [origin z0] [nlayers N] [stress yes|no]
     The engine (its glue) gives
       double number(const char *name, const char *text), int integer(name, text):
         the value, or its error;
       void fail(const std::string &message): the error (does not return). */
  struct LayerArgs {
    int dim = -1;            // layer normal: 0, 1, 2
    double spacing = 0.0;    // layer distance l0
    double origin = NAN;     // NaN: the group's lowest position (default_layers)
    int nlayers = 0;         // 0: up to the group's highest position (default_layers)
    bool stress = true;
  };

  template <class Engine>
  LayerArgs parse_layers(int iarg, int narg, char **arg, bool triclinic, int dimension, const char *style,
                         Engine &engine)
  {
    const std::string s = style;
    LayerArgs out;
    for (; iarg < narg; iarg += 2) {
      const std::string key = arg[iarg];
      if (iarg + 1 >= narg) engine.fail(s + ": keyword " + key + " needs a value");
      const std::string value = arg[iarg + 1];
      if (key == "dim") {
        if (value == "x" || value == "y" || value == "z") out.dim = value[0] - 'x';
        else engine.fail(s + ": dim must be x, y or z, got '" + value + "'");
      } else if (key == "spacing") {
        out.spacing = engine.number("spacing", value.c_str());
        if (!(out.spacing > 0.0)) engine.fail(s + ": spacing must be > 0, got '" + value + "'");
      } else if (key == "origin") {
        out.origin = engine.number("origin", value.c_str());
      } else if (key == "nlayers") {
        out.nlayers = engine.integer("nlayers", value.c_str());
        if (out.nlayers < 1 || out.nlayers > MAX_LAYERS)
          engine.fail(s + ": nlayers must be >= 1 and <= " + std::to_string(MAX_LAYERS) + ", got '" + value + "'");
      } else if (key == "stress") {
        if (value == "yes" || value == "no") out.stress = value == "yes";
        else engine.fail(s + ": stress must be yes or no, got '" + value + "'");
      } else {
        engine.fail(s + ": unknown keyword '" + key + "' (expected dim, spacing, origin, nlayers, stress)");
      }
    }
    if (out.dim < 0) engine.fail(s + ": keyword dim is required");
    if (out.spacing <= 0.0) engine.fail(s + ": keyword spacing is required");
    if (triclinic) engine.fail(s + " does not support triclinic boxes");
    if (out.dim == 2 && dimension == 2) engine.fail(s + ": dim z in a 2d simulation");
    return out;
  }

  // shortest text that reads back as v
  inline std::string text(double v)
  {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    return std::string(buf, r.ptr);
  }

  // origin or nlayers not given: from the group's extent along dim (atoms
  // i < nlocal with mask[i] & groupbit, over the ranks of world)
  template <class Engine>
  void default_layers(LayerArgs &a, int nlocal, const int *mask, int groupbit, double *const *x, MPI_Comm world,
                      const char *style, const char *group, Engine &engine)
  {
    if (!std::isnan(a.origin) && a.nlayers > 0) return;
    const std::string s = style;
    double local[2] = {INFINITY, INFINITY};    // lowest position, minus the highest
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & groupbit) {
        local[0] = std::fmin(local[0], x[i][a.dim]);
        local[1] = std::fmin(local[1], -x[i][a.dim]);
      }
    double lowest[2];
    MPI_Allreduce(local, lowest, 2, MPI_DOUBLE, MPI_MIN, world);
    const double lo = lowest[0], hi = -lowest[1];
    if (!std::isfinite(lo)) engine.fail(s + ": group " + group + " is empty");
    if (std::isnan(a.origin)) a.origin = lo;
    if (a.nlayers > 0) return;
    const double count = std::floor((hi - a.origin) / a.spacing + 0.5) + 1.0;    // as a double: no int overflow
    if (count < 1.0)
      engine.fail(s + ": no layer between origin " + text(a.origin) + " and the group's top " + text(hi));
    if (count > MAX_LAYERS)
      engine.fail(s + ": spacing " + text(a.spacing) + " gives " + text(count) + " layers from origin " +
                  text(a.origin) + " to the group's top " + text(hi) + ", more than " +
                  std::to_string(MAX_LAYERS) + "; give nlayers or a larger spacing");
    a.nlayers = (int) count;
  }

  // layer of a reference position along the layer normal; -1 outside 0..nlayers-1
  inline int layer_of(double position, double origin, double spacing, int nlayers)
  {
    const int layer = (int) std::floor((position - origin) / spacing + 0.5);
    return (layer < 0 || layer >= nlayers) ? -1 : layer;
  }

  // Add one particle to its layer's sums.  Stress: (m v v + virial) summed,
  // positive in compression as the engines' pressure; virial may be null
  // (no stress asked for).  mvv2e, nktv2p: the engine's unit factors.
  inline void add_particle(double *sum, double mass, const double *x, const double *reference,
                           const double *v, const double *virial, double mvv2e, double nktv2p)
  {
    sum[SUM_COUNT] += 1.0;
    if (virial) {
      const double m = mass * mvv2e;
      const double kinetic[6] = {m * v[0] * v[0], m * v[1] * v[1], m * v[2] * v[2],
                                 m * v[0] * v[1], m * v[0] * v[2], m * v[1] * v[2]};
      for (int k = 0; k < 6; k++) sum[SUM_STRESS + k] += (kinetic[k] + virial[k]) * nktv2p;
    }
    for (int k = 0; k < 3; k++) {
      sum[SUM_DISPLACEMENT + k] += x[k] - reference[k];
      sum[SUM_VELOCITY + k] += v[k];
    }
  }

  // Add the group's atoms (i < nlocal, mask[i] & groupbit) to the local sums.
  // A reference position is the unwrapped position at the first call
  // (reference[i][3] = 0: not set yet); unmap(i, out) is the engine's
  // unwrapped position.  virial null: no stress.  Returns the atoms outside
  // the layers.
  template <class Unmap>
  int accumulate(std::vector<double> &local, int nlocal, const int *mask, int groupbit, Unmap unmap,
                 double **reference, double **v, const double *rmass, const double *mass, const int *type,
                 double **virial, int dim, double origin, double spacing, int nlayers, double mvv2e,
                 double nktv2p)
  {
    std::fill(local.begin(), local.end(), 0.0);
    int outside = 0;
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      double unwrapped[3];
      unmap(i, unwrapped);
      if (reference[i][3] == 0.0) {
        for (int k = 0; k < 3; k++) reference[i][k] = unwrapped[k];
        reference[i][3] = 1.0;
      }
      const int layer = layer_of(reference[i][dim], origin, spacing, nlayers);
      if (layer < 0) {
        outside++;
        continue;
      }
      add_particle(&local[(size_t) NSUM * layer], rmass ? rmass[i] : mass[type[i]], unwrapped, reference[i],
                   v[i], virial ? virial[i] : nullptr, mvv2e, nktv2p);
    }
    return outside;
  }

  // The rows from the reduced sums; volume = layer distance x cross-section.
  // Stress columns NaN without stress, means 0 in an empty layer.
  inline void fill_rows(double **array, const std::vector<double> &global, int nlayers, double origin,
                        double spacing, double volume, bool stress)
  {
    for (int l = 0; l < nlayers; l++) {
      const double *sum = &global[(size_t) NSUM * l];
      const double count = sum[SUM_COUNT];
      array[l][INDEX] = l;
      array[l][POSITION] = origin + l * spacing;
      array[l][COUNT] = count;
      for (int k = 0; k < 6; k++) array[l][SXX + k] = stress ? sum[SUM_STRESS + k] / volume : NAN;
      for (int k = 0; k < 3; k++) {
        array[l][UX + k] = count > 0 ? sum[SUM_DISPLACEMENT + k] / count : 0.0;
        array[l][VX + k] = count > 0 ? sum[SUM_VELOCITY + k] / count : 0.0;
      }
    }
  }

  // layer volume: the layer distance times the box's cross-section across dim
  inline double layer_volume(double spacing, const double *prd, int dim, int dimension)
  {
    double volume = spacing;
    for (int k = 0; k < 3; k++)
      if (k != dim && !(k == 2 && dimension == 2)) volume *= prd[k];
    return volume;
  }

  // the per-atom virial (6 values) of ghosts, summed back to their owners
  inline int pack_virial(double *const *virial, int n, int first, double *buf)
  {
    int m = 0;
    for (int i = first; i < first + n; i++)
      for (int k = 0; k < 6; k++) buf[m++] = virial[i][k];
    return m;
  }
  inline void unpack_virial(double **virial, int n, const int *list, const double *buf)
  {
    int m = 0;
    for (int i = 0; i < n; i++)
      for (int k = 0; k < 6; k++) virial[list[i]][k] += buf[m++];
  }

  // smallest and largest layer count, and empty layers (the spacing check)
  inline void count_range(const std::vector<double> &global, int nlayers, double &lo, double &hi, int &empty)
  {
    lo = hi = global[SUM_COUNT];
    empty = 0;
    for (int l = 0; l < nlayers; l++) {
      const double count = global[(size_t) NSUM * l + SUM_COUNT];
      lo = std::fmin(lo, count);
      hi = std::fmax(hi, count);
      if (count == 0.0) empty++;
    }
  }

}    // namespace layers
}    // namespace granwave

#endif
