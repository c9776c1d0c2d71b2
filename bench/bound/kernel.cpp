/* ----------------------------------------------------------------------
   granwave bench/bound/kernel.cpp: the batched force loop of
   pair_style gran/hooke/stickslip outside LAMMPS, to measure where its time
   goes against the bound of bench/bound/bytes.py.

     g++ -O3 -std=c++17 -fno-math-errno -fno-trapping-math -mavx2 -mfma -I src \
         -o kernel bench/bound/kernel.cpp          (bench/bound/run.sh does it)
     ./kernel > kernel.json

   The scene is that of examples/benchmark/in.bench, built as LAMMPS builds it
   (4 Feb 2025, 1 rank, newton on): the FCC packing in create_atoms order,
   sorted by Atom::sort at the setup (bins of half the neighbour cutoff), the
   ghosts of the periodic x and y by CommBrick::borders (swap order, x + L),
   the half neighbour list of NPairBin<half, newton, size> (own bin first,
   then the upper-half stencil; the history bit set on touching pairs), the
   history and touch flags contiguous per atom i in list order (as fix
   neigh/history's pages), per-atom 3-vectors contiguous (atom->x[0]).

   The loop is a copy of GW_BATCH of src/pair_gran_hooke_stickslip_kernel.inc
   (NEWTON = 1; EV_NONE, and EV_VATOM with Pair::ev_setup's zeroing of vatom
   every 3rd step, as compute stress/layer asks in the bench) calling the law
   of src/contact_law.h itself.  Three variants of the timed call:
     full     the loop as in the plugin;
     nolaw    the same gathers, batches and scatters, the law replaced by
              copies (what is left is the data movement of the loop);
     streams  only the arrays that must come from memory every step, walked
              in order: neighbour indices, history read + write, touch flags,
              per-i list pointers, and every per-atom array once.
   Between the timed calls the rest of a step touches the same arrays as
   LAMMPS does (reverse comm of ghost forces, integration, forward comm of
   x, v, omega to the ghosts, force clear), untimed, so that the caches hold
   what they would.  Prints JSON.
------------------------------------------------------------------------- */
#include "contact_law.h"

#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using granwave::ContactParams;
using granwave::FRICTIONLESS;
using granwave::SPRING_FRICTION;
using granwave::TangentialState;
using granwave::Vec3;

#define _noalias __restrict
static const int NEIGHMASK = 0x1FFFFFFF;    // LAMMPS lmptype.h
static const int HISTBITS = 29;
static const double UNSTABLE_OVERLAP = 0.5;
enum { EV_NONE = 0, EV_VATOM = 2 };
enum { FULL = 0, NOLAW = 1 };

static double now()
{
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

template <class T> static T *alloc(size_t n)
{
  void *p = nullptr;
  if (posix_memalign(&p, 64, (n ? n : 1) * sizeof(T))) abort();
  std::memset(p, 0, (n ? n : 1) * sizeof(T));
  return static_cast<T *>(p);
}

__attribute__((noinline)) static void fail(const char *what)
{
  std::fprintf(stderr, "kernel: %s\n", what);
  std::exit(1);
}

/* ---------------- the scene ---------------- */

struct Scene {
  int ncell = 0, nlayers = 0, nlocal = 0, nghost = 0, nall = 0;
  double radius0 = 1e-3, skin = 1e-4, dt = 1e-6 / 3;
  double boxlo[3] = {0, 0, 0}, boxhi[3] = {0, 0, 0};
  Vec3 *x = nullptr, *v = nullptr, *f = nullptr, *omega = nullptr, *torque = nullptr;
  double *radius = nullptr;
  double (*vatom)[6] = nullptr;
  std::vector<int> owner;             // ghost g -> the local atom it images
  std::vector<Vec3> shift;            // ghost g: x_g = x_owner + shift
  // half neighbour list and history, contiguous per atom i as the pages are
  int *ilist = nullptr, *numneigh = nullptr, **firstneigh = nullptr, *neigh = nullptr;
  int **firsttouch = nullptr, *touch = nullptr;
  double **firsthistory = nullptr, *history = nullptr;
  long npairs = 0, ncontacts = 0, ghost_pairs = 0;
  int max_local_offset = 0;    // largest |j - i| of a local pair: the window of the j gathers
  int stride = 4;
};

static void build_scene(Scene &s, int ncell, int nlayers, int stride)
{
  s.ncell = ncell;
  s.nlayers = nlayers;
  s.stride = stride;
  const double d = 2 * s.radius0, dc = d * (1.0 - 1e-3), l0z = dc / std::sqrt(2.0);
  s.boxlo[0] = s.boxlo[1] = 0.0;
  s.boxhi[0] = s.boxhi[1] = ncell * dc;
  s.boxlo[2] = -0.5 * l0z;
  s.boxhi[2] = (nlayers - 0.5) * l0z;
  // create_atoms: loops z, y, x cells and the basis (0,0,0), (0.5,0.5,0.5) of a3 = sqrt(2) dc
  std::vector<Vec3> pos;
  for (int k = 0; k < nlayers / 2; k++)
    for (int j = 0; j < ncell; j++)
      for (int i = 0; i < ncell; i++)
        for (int m = 0; m < 2; m++)
          pos.push_back({(i + 0.5 * m) * dc, (j + 0.5 * m) * dc, (k + 0.5 * m) * std::sqrt(2.0) * dc});
  const int nlocal = (int) pos.size();
  const double cutneigh = d + s.skin;    // 2 r + skin: the neighbour cutoff and the ghost cutoff
  // Atom::sort at the setup: bins of half the neighbour cutoff, stable within a bin
  {
    const double binsize = 0.5 * cutneigh;
    int nb[3];
    double inv[3];
    for (int a = 0; a < 3; a++) {
      nb[a] = std::max(1, (int) ((s.boxhi[a] - s.boxlo[a]) / binsize));
      inv[a] = nb[a] / (s.boxhi[a] - s.boxlo[a]);
    }
    auto bin = [&](const Vec3 &p) {
      const double c[3] = {p.x, p.y, p.z};
      int ib[3];
      for (int a = 0; a < 3; a++) ib[a] = std::min(std::max((int) ((c[a] - s.boxlo[a]) * inv[a]), 0), nb[a] - 1);
      return (long) ib[2] * nb[1] * nb[0] + ib[1] * nb[0] + ib[0];
    };
    std::vector<int> perm(nlocal);
    for (int i = 0; i < nlocal; i++) perm[i] = i;
    std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return bin(pos[a]) < bin(pos[b]); });
    std::vector<Vec3> sorted(nlocal);
    for (int i = 0; i < nlocal; i++) sorted[i] = pos[perm[i]];
    pos.swap(sorted);
  }
  // CommBrick::borders, one rank: x then y (z is not periodic); both swaps of a
  // dimension scan the atoms present before it; x <= lo + cut -> +L, x >= hi - cut -> -L
  std::vector<int> own(nlocal);
  std::vector<Vec3> sh(nlocal, Vec3{0, 0, 0});
  for (int i = 0; i < nlocal; i++) own[i] = i;
  for (int dim = 0; dim < 2; dim++) {
    const int nlast = (int) pos.size();
    const double L = s.boxhi[dim] - s.boxlo[dim];
    for (int swap = 0; swap < 2; swap++)
      for (int i = 0; i < nlast; i++) {
        const double c = dim == 0 ? pos[i].x : pos[i].y;
        const bool send = swap == 0 ? c <= s.boxlo[dim] + cutneigh : c >= s.boxhi[dim] - cutneigh;
        if (!send) continue;
        Vec3 p = pos[i], q = sh[i];
        const double dx = (swap == 0 ? 1.0 : -1.0) * L;
        if (dim == 0) {
          p.x += dx;
          q.x += dx;
        } else {
          p.y += dx;
          q.y += dx;
        }
        pos.push_back(p);
        own.push_back(own[i]);
        sh.push_back(q);
      }
  }
  const int nall = (int) pos.size();
  s.nlocal = nlocal;
  s.nall = nall;
  s.nghost = nall - nlocal;
  s.owner.assign(own.begin() + nlocal, own.end());
  s.shift.assign(sh.begin() + nlocal, sh.end());
  s.x = alloc<Vec3>(nall);
  s.v = alloc<Vec3>(nall);
  s.f = alloc<Vec3>(nall);
  s.omega = alloc<Vec3>(nall);
  s.torque = alloc<Vec3>(nall);
  s.radius = alloc<double>(nall);
  s.vatom = reinterpret_cast<double (*)[6]>(alloc<double>(6L * nall));
  unsigned long long r = 88172645463325252ull;
  auto rnd = [&]() {    // in [-1, 1)
    r ^= r << 13;
    r ^= r >> 7;
    r ^= r << 17;
    return (double) (r >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  };
  for (int i = 0; i < nall; i++) {
    s.x[i] = pos[i];
    s.radius[i] = s.radius0;
  }
  for (int i = 0; i < nlocal; i++) {    // small motion: the contacts stay, the springs grow
    s.v[i] = {1e-4 * rnd(), 1e-4 * rnd(), 1e-4 * rnd()};
    s.omega[i] = {0.1 * rnd(), 0.1 * rnd(), 0.1 * rnd()};
  }
  for (int g = 0; g < s.nghost; g++) {
    s.v[nlocal + g] = s.v[s.owner[g]];
    s.omega[nlocal + g] = s.omega[s.owner[g]];
  }
  // NBinStandard + NStencilBin<half, 3d> + NPairBin<half, newton, size>
  const double binsize = 0.5 * cutneigh;
  int nb[3];
  double bsz[3], inv[3];
  for (int a = 0; a < 3; a++) {
    nb[a] = std::max(1, (int) ((s.boxhi[a] - s.boxlo[a]) / binsize));
    bsz[a] = (s.boxhi[a] - s.boxlo[a]) / nb[a];
    inv[a] = 1.0 / bsz[a];
  }
  auto coord2bin = [&](const Vec3 &p, int ib[3]) {
    const double c[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; a++) {
      if (c[a] >= s.boxhi[a])
        ib[a] = (int) ((c[a] - s.boxhi[a]) * inv[a]) + nb[a];
      else if (c[a] >= s.boxlo[a])
        ib[a] = std::min((int) ((c[a] - s.boxlo[a]) * inv[a]), nb[a] - 1);
      else
        ib[a] = (int) ((c[a] - s.boxlo[a]) * inv[a]) - 1;
    }
  };
  int sxyz[3];
  for (int a = 0; a < 3; a++) {
    sxyz[a] = (int) (cutneigh * inv[a]);
    if (sxyz[a] * bsz[a] < cutneigh) sxyz[a]++;
  }
  auto bin_distance = [&](int i, int j, int k) {
    const double dx = i > 0 ? (i - 1) * bsz[0] : i == 0 ? 0.0 : (i + 1) * bsz[0];
    const double dy = j > 0 ? (j - 1) * bsz[1] : j == 0 ? 0.0 : (j + 1) * bsz[1];
    const double dz = k > 0 ? (k - 1) * bsz[2] : k == 0 ? 0.0 : (k + 1) * bsz[2];
    return dx * dx + dy * dy + dz * dz;
  };
  std::vector<std::array<int, 3>> stencil;
  stencil.push_back({0, 0, 0});
  for (int k = 0; k <= sxyz[2]; k++)
    for (int j = -sxyz[1]; j <= sxyz[1]; j++)
      for (int i = -sxyz[0]; i <= sxyz[0]; i++) {
        if (k <= 0 && j <= 0 && (j != 0 || i <= 0)) continue;
        if (bin_distance(i, j, k) < cutneigh * cutneigh) stencil.push_back({i, j, k});
      }
  // bins: key -> atoms, locals ascending then ghosts ascending (bin_atoms' reverse insertion)
  const int off = 4;    // bins of ghosts lie below 0 and above nb
  const int mb[3] = {nb[0] + 2 * off, nb[1] + 2 * off, nb[2] + 2 * off};
  std::vector<std::vector<int>> bins((size_t) mb[0] * mb[1] * mb[2]);
  std::vector<long> atom2bin(nall);
  for (int i = 0; i < nall; i++) {
    int ib[3];
    coord2bin(s.x[i], ib);
    const long key = ((long) (ib[2] + off) * mb[1] + (ib[1] + off)) * mb[0] + (ib[0] + off);
    atom2bin[i] = key;
    bins[key].push_back(i);
  }
  std::vector<std::vector<int>> lists(nlocal);
  long npairs = 0, ncontacts = 0;
  for (int i = 0; i < nlocal; i++) {
    const Vec3 xi = s.x[i];
    const long key = atom2bin[i];
    const int bx = (int) (key % mb[0]), by = (int) (key / mb[0] % mb[1]), bz = (int) (key / mb[0] / mb[1]);
    for (size_t st = 0; st < stencil.size(); st++) {
      const int cx = bx + stencil[st][0], cy = by + stencil[st][1], cz = bz + stencil[st][2];
      if (cx < 0 || cy < 0 || cz < 0 || cx >= mb[0] || cy >= mb[1] || cz >= mb[2]) continue;
      const std::vector<int> &b = bins[((long) cz * mb[1] + cy) * mb[0] + cx];
      for (int j : b) {
        if (st == 0) {
          if (j < nlocal && j <= i) continue;    // rest of i's bin
          if (j >= nlocal) {
            if (s.x[j].z < xi.z) continue;
            if (s.x[j].z == xi.z) {
              if (s.x[j].y < xi.y) continue;
              if (s.x[j].y == xi.y && s.x[j].x < xi.x) continue;
            }
          }
        }
        const double dx = xi.x - s.x[j].x, dy = xi.y - s.x[j].y, dz = xi.z - s.x[j].z;
        const double rsq = dx * dx + dy * dy + dz * dz;
        const double radsum = s.radius[i] + s.radius[j], cut = radsum + s.skin;
        if (rsq <= cut * cut) {
          int jh = j;
          if (rsq < radsum * radsum) {
            jh ^= 1 << HISTBITS;
            ncontacts++;
          }
          lists[i].push_back(jh);
          npairs++;
          if (j >= nlocal) s.ghost_pairs++;
          else s.max_local_offset = std::max(s.max_local_offset, std::abs(j - i));
        }
      }
    }
  }
  s.npairs = npairs;
  s.ncontacts = ncontacts;
  s.ilist = alloc<int>(nlocal);
  s.numneigh = alloc<int>(nlocal);
  s.firstneigh = alloc<int *>(nlocal);
  s.neigh = alloc<int>(npairs);
  s.firsttouch = alloc<int *>(nlocal);
  s.touch = alloc<int>(npairs);
  s.firsthistory = alloc<double *>(nlocal);
  s.history = alloc<double>(npairs * stride);
  long o = 0;
  for (int i = 0; i < nlocal; i++) {
    s.ilist[i] = i;
    s.numneigh[i] = (int) lists[i].size();
    s.firstneigh[i] = s.neigh + o;
    s.firsttouch[i] = s.touch + o;
    s.firsthistory[i] = s.history + o * stride;
    for (size_t jj = 0; jj < lists[i].size(); jj++) s.neigh[o + jj] = lists[i][jj];
    o += (long) lists[i].size();
  }
}

/* ---------------- the rest of a step (untimed) ---------------- */

static double rest_sink = 0.0;
static void rest_of_step(Scene &s, bool virial_step)
{
  const int nlocal = s.nlocal;
  // reverse comm: ghost forces and torques to their owners
  for (int g = 0; g < s.nghost; g++) {
    const int i = s.owner[g];
    s.f[i] = s.f[i] + s.f[nlocal + g];
    s.torque[i] = s.torque[i] + s.torque[nlocal + g];
  }
  // compute stress/layer + fix ave/time on virial steps: read the per-atom virial
  if (virial_step) {
    double q = 0.0;
    for (int i = 0; i < nlocal; i++) q += s.vatom[i][2];
    rest_sink += q;
  }
  // fix nve/sphere reads f and torque, moves x (velocities kept: a steady scene)
  double q = 0.0;
  for (int i = 0; i < nlocal; i++) {
    q += s.f[i].z + s.torque[i].z;
    s.x[i] = s.x[i] + s.dt * s.v[i];
  }
  rest_sink += q;
  // forward comm (comm_modify vel yes): x, v, omega of the ghosts
  for (int g = 0; g < s.nghost; g++) {
    const int i = s.owner[g];
    s.x[nlocal + g] = s.x[i] + s.shift[g];
    s.v[nlocal + g] = s.v[i];
    s.omega[nlocal + g] = s.omega[i];
  }
  // force_clear
  std::memset((void *) s.f, 0, sizeof(Vec3) * s.nall);
  std::memset((void *) s.torque, 0, sizeof(Vec3) * s.nall);
}

/* ---------------- the loop of the plugin ---------------- */

__attribute__((always_inline)) static inline void tally_pair_virial(double *vi, double *vatom_j, double dx,
                                                                    double dy, double dz, double fx, double fy,
                                                                    double fz)
{
  const double w[6] = {dx * fx, dy * fy, dz * fz, dx * fy, dx * fz, dy * fz};
  for (int m = 0; m < 6; m++) vi[m] += w[m];
  if (vatom_j)
    for (int m = 0; m < 6; m++) vatom_j[m] += 0.5 * w[m];
}

__attribute__((noinline)) static void unstable_contact(int, int, double) { fail("unstable contact"); }
__attribute__((noinline)) static void coincident(int, int) { fail("coincident atoms"); }

static long rare_total = 0;    // contacts the vectorised pass left to the scalar law
static bool count_rare = false;    // only on an untimed step

// GW_BATCH<MODEL, NEWTON = 1, EVFLAG> of pair_gran_hooke_stickslip_kernel.inc; LAW = NOLAW: copies
template <int MODEL, int EVFLAG, int LAW> static void eval_batch(Scene &s, const ContactParams &law1, bool history_update)
{
  constexpr int BATCH = 64;
  constexpr bool FRICTION = MODEL != FRICTIONLESS;
  constexpr int NEWTON = 1;
  granwave::ContactBatch<BATCH> b;
  int bi[BATCH], bj[BATCH];
  double *bh[BATCH];

  if (EVFLAG == EV_VATOM)    // Pair::ev_setup: vatom zeroed over nall (newton on)
    for (int i = 0; i < s.nall; i++)
      for (int m = 0; m < 6; m++) s.vatom[i][m] = 0.0;

  const Vec3 *_noalias const x = s.x;
  const Vec3 *_noalias const v = s.v;
  Vec3 *_noalias const f = s.f;
  const Vec3 *_noalias const omega = FRICTION ? s.omega : nullptr;
  Vec3 *_noalias const torque = FRICTION ? s.torque : nullptr;
  double (*const vatom_)[6] = EVFLAG == EV_VATOM ? s.vatom : nullptr;
  const double *radius = s.radius;
  const int nlocal = s.nlocal;
  const int stride = s.stride;
  const double dt_step = history_update ? s.dt : 0.0;

  const int inum = s.nlocal;
  const int *ilist = s.ilist;
  const int *numneigh = s.numneigh;
  int **firstneigh = s.firstneigh;
  int **firsttouch = FRICTION ? s.firsttouch : nullptr;
  double **firsthistory = FRICTION ? s.firsthistory : nullptr;

  int count = 0;
  auto flush = [&]() __attribute__((always_inline)) {
    if constexpr (LAW == NOLAW) {
      for (int k = 0; k < count; k++) {    // the outputs from the inputs, no arithmetic
        b.overlap[k] = 0.0;
        b.fx[k] = b.dx[k];
        b.fy[k] = b.dy[k];
        b.fz[k] = b.dz[k];
        if (FRICTION) {
          b.tx[k] = b.wx[k];
          b.ty[k] = b.wy[k];
          b.tz[k] = b.wz[k];
          for (int m = 0; m < 4; m++) b.next[4 * k + m] = b.stored[4 * k + m];
        }
      }
    } else if constexpr (FRICTION) {
      granwave::batch_force<MODEL == SPRING_FRICTION>(law1, b, granwave::batch_pad<4, true>(b, count), dt_step);
      if (__builtin_expect(count_rare, 0))
        for (int k = 0; k < count; k++) rare_total += b.rare[k];
    } else {
      granwave::batch_normal_force(law1, b, granwave::batch_pad<4, false>(b, count));
    }
    int k = 0;
    while (k < count) {
      const int i = bi[k];
      const double radi = radius[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
      double vi[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      for (; k < count && bi[k] == i; k++) {
        const int j = bj[k];
        const double radj = radius[j];
        if (__builtin_expect(b.overlap[k] > UNSTABLE_OVERLAP * std::min(radi, radj), 0))
          unstable_contact(i, j, b.overlap[k]);
        if (FRICTION && history_update)
          granwave::store_history<MODEL>(bh[k], &b.next[4 * k]);
        fxi += b.fx[k];
        fyi += b.fy[k];
        fzi += b.fz[k];
        if (FRICTION) {
          txi -= radi * b.tx[k];
          tyi -= radi * b.ty[k];
          tzi -= radi * b.tz[k];
        }
        if (NEWTON || j < nlocal) {
          f[j].x -= b.fx[k];
          f[j].y -= b.fy[k];
          f[j].z -= b.fz[k];
          if (FRICTION) {
            torque[j].x -= radj * b.tx[k];
            torque[j].y -= radj * b.ty[k];
            torque[j].z -= radj * b.tz[k];
          }
        }
        if (EVFLAG == EV_VATOM)
          tally_pair_virial(vi, (NEWTON || j < nlocal) ? vatom_[j] : nullptr, b.dx[k], b.dy[k], b.dz[k], b.fx[k],
                            b.fy[k], b.fz[k]);
      }
      f[i].x += fxi;
      f[i].y += fyi;
      f[i].z += fzi;
      if (FRICTION) {
        torque[i].x += txi;
        torque[i].y += tyi;
        torque[i].z += tzi;
      }
      if (EVFLAG == EV_VATOM)
        for (int m = 0; m < 6; m++) vatom_[i][m] += 0.5 * vi[m];
    }
    count = 0;
  };

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i].x, yi = x[i].y, zi = x[i].z;
    const double radi = radius[i];
    const Vec3 vi = v[i];
    const Vec3 wi = FRICTION ? radi * omega[i] : Vec3{0.0, 0.0, 0.0};
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    int *touch = FRICTION ? firsttouch[i] : nullptr;
    double *allhistory = FRICTION ? firsthistory[i] : nullptr;
    // as the plugin: an atom's contacts may span two batches
    if (ii + 8 < inum) {    // as the plugin: the history of the atom 8 ahead and the
      const int ia = ilist[ii + 8];    // per-atom data of its furthest neighbour
      if (FRICTION)
        for (int line = 0; line < 4; line++) __builtin_prefetch(firsthistory[ia] + 8 * line, 1, 0);
      if (numneigh[ia] > 0) {
        const int ja = firstneigh[ia][numneigh[ia] - 1] & NEIGHMASK;
        __builtin_prefetch(&x[ja], 0, 0);
        __builtin_prefetch(&v[ja], 0, 0);
        __builtin_prefetch(&radius[ja], 0, 0);
        __builtin_prefetch(&f[ja], 1, 0);
        if (FRICTION) {
          __builtin_prefetch(&omega[ja], 0, 0);
          __builtin_prefetch(&torque[ja], 1, 0);
        }
        if (EVFLAG == EV_VATOM) {
          __builtin_prefetch(&vatom_[ja][0], 1, 0);
          __builtin_prefetch(&vatom_[ja][5], 1, 0);
        }
      }
    }

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j].x;
      const double dely = yi - x[j].y;
      const double delz = zi - x[j].z;
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = radius[j];
      const double radsum = radi + radj;
      double *h = FRICTION ? &allhistory[stride * jj] : nullptr;
      if (rsq >= radsum * radsum) {
        if (FRICTION) {
          touch[jj] = 0;
          for (int m = 0; m < stride; m++) h[m] = 0.0;
        }
        continue;
      }
      if (__builtin_expect(rsq == 0.0, 0)) coincident(i, j);
      if (count == BATCH) flush();
      const int k = count++;
      b.dx[k] = delx;
      b.dy[k] = dely;
      b.dz[k] = delz;
      b.radsum[k] = radsum;
      b.vx[k] = vi.x - v[j].x;
      b.vy[k] = vi.y - v[j].y;
      b.vz[k] = vi.z - v[j].z;
      if (FRICTION) {
        touch[jj] = 1;
        b.wx[k] = wi.x + radj * omega[j].x;
        b.wy[k] = wi.y + radj * omega[j].y;
        b.wz[k] = wi.z + radj * omega[j].z;
        granwave::load_history<MODEL>(h, &b.stored[4 * k]);
        bh[k] = h;
      }
      bi[k] = i;
      bj[k] = j;
    }
  }
  if (count > 0) flush();
}

/* the streamed arrays only, in order: what must come from memory every step */
template <int MODEL, int EVFLAG> static void eval_streams(Scene &s)
{
  constexpr bool FRICTION = MODEL != FRICTIONLESS;
  if (EVFLAG == EV_VATOM)
    for (int i = 0; i < s.nall; i++)
      for (int m = 0; m < 6; m++) s.vatom[i][m] = 0.0;
  const Vec3 *_noalias const x = s.x;
  const Vec3 *_noalias const v = s.v;
  Vec3 *_noalias const f = s.f;
  const Vec3 *_noalias const omega = s.omega;
  Vec3 *_noalias const torque = s.torque;
  const double *_noalias radius = s.radius;
  const int stride = s.stride;
  for (int ii = 0; ii < s.nlocal; ii++) {
    const int i = s.ilist[ii];
    const int *_noalias jlist = s.firstneigh[i];
    const int jnum = s.numneigh[i];
    int acc = 0;
    for (int jj = 0; jj < jnum; jj++) acc += jlist[jj] & NEIGHMASK;
    if (FRICTION) {
      int *_noalias touch = s.firsttouch[i];
      double *_noalias h = s.firsthistory[i];
      for (int jj = 0; jj < jnum; jj++) touch[jj] = 1;
      for (int m = 0; m < stride * jnum; m++) h[m] = 0.999 * h[m];
    }
    // the atom's own data, once (x, v, radius read; f RMW; omega read, torque RMW)
    const double a = 1e-30 * acc;
    f[i].x += a * x[i].x + v[i].x * radius[i];
    f[i].y += a * x[i].y + v[i].y;
    f[i].z += a * x[i].z + v[i].z;
    if (FRICTION) {
      torque[i].x += omega[i].x;
      torque[i].y += omega[i].y;
      torque[i].z += omega[i].z;
    }
    if (EVFLAG == EV_VATOM)
      for (int m = 0; m < 6; m++) s.vatom[i][m] += a;
  }
  for (int i = s.nlocal; i < s.nall; i++) {    // ghosts: read as j, f (torque) written
    f[i].x += x[i].x * radius[i] + v[i].x;
    f[i].y += v[i].y;
    f[i].z += v[i].z;
    if (FRICTION) {
      torque[i].x += omega[i].x;
      torque[i].y += omega[i].y;
      torque[i].z += omega[i].z;
    }
    if (EVFLAG == EV_VATOM) s.vatom[i][0] += f[i].x;
  }
}

/* ---------------- driver ---------------- */

template <int MODEL> static double timed_step(Scene &s, const ContactParams &law, int variant, bool virial)
{
  const double t0 = now();
  if (variant == 0) {
    if (virial) eval_batch<MODEL, EV_VATOM, FULL>(s, law, true);
    else eval_batch<MODEL, EV_NONE, FULL>(s, law, true);
  } else if (variant == 1) {
    if (virial) eval_batch<MODEL, EV_VATOM, NOLAW>(s, law, true);
    else eval_batch<MODEL, EV_NONE, NOLAW>(s, law, true);
  } else {
    if (virial) eval_streams<MODEL, EV_VATOM>(s);
    else eval_streams<MODEL, EV_NONE>(s);
  }
  return now() - t0;
}

static const char *VARIANTS[3] = {"full", "nolaw", "streams"};

int main(int argc, char **argv)
{
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  const double t_start = now();
  struct Size {
    int ncell, nlayers, steps;
  } sizes[3] = {{4, 200, 300}, {16, 200, 60}, {32, 400, 30}};
  std::printf("{\"repeats\": %d, \"cases\": [", repeats);
  bool first = true;
  for (const Size &z : sizes)
    for (int model = 0; model < 2; model++) {
      const bool friction = model == 1;
      Scene s;
      build_scene(s, z.ncell, z.nlayers, friction ? 4 : 0);
      const ContactParams law = {1e5, 0.0, friction ? 2e4 : 0.0, 0.0, friction ? 0.5 : 0.0, friction ? 0.5 : 0.0};
      // setup step (run 0: dt = 0 in the history), then the runs
      if (friction) eval_batch<SPRING_FRICTION, EV_NONE, FULL>(s, law, false);
      else eval_batch<FRICTIONLESS, EV_NONE, FULL>(s, law, false);
      rest_of_step(s, false);
      std::vector<double> times[3];
      rare_total = 0;
      for (int rep = 0; rep < repeats; rep++)
        for (int variant = 0; variant < 3; variant++) {
          double t = 0.0;
          for (int step = 1; step <= z.steps; step++) {
            const bool virial = step % 3 == 0;
            t += friction ? timed_step<SPRING_FRICTION>(s, law, variant, virial)
                          : timed_step<FRICTIONLESS>(s, law, variant, virial);
            rest_of_step(s, virial);
          }
          times[variant].push_back(t / ((double) s.ncontacts * z.steps) * 1e9);
        }
      count_rare = true;    // one more step, untimed: how many contacts were tilted or sliding
      if (friction) eval_batch<SPRING_FRICTION, EV_NONE, FULL>(s, law, true);
      count_rare = false;
      std::printf("%s\n {\"particles\": %d, \"model\": \"%s\", \"nlocal\": %d, \"nghost\": %d, \"pairs\": %ld, "
                  "\"contacts\": %ld, \"ghost_pairs\": %ld, \"max_local_j_offset\": %d, \"steps\": %d, \"virial_every\": 3, \"rare_contacts_last_step\": %ld, \"ns_per_contact\": {",
                  first ? "" : ",", s.nlocal, friction ? "frictional" : "frictionless", s.nlocal, s.nghost, s.npairs,
                  s.ncontacts, s.ghost_pairs, s.max_local_offset, z.steps, rare_total);
      for (int variant = 0; variant < 3; variant++) {
        std::printf("%s\"%s\": [", variant ? ", " : "", VARIANTS[variant]);
        for (size_t r = 0; r < times[variant].size(); r++) std::printf("%s%.4f", r ? ", " : "", times[variant][r]);
        std::printf("]");
      }
      std::printf("}}");
      std::fflush(stdout);
      first = false;
    }
  std::printf("],\n \"sink\": %g, \"seconds\": %.2f}\n", rest_sink * 0.0, now() - t_start);
  return 0;
}
