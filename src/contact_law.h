/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   Contact law of Mouraille & Luding, J. Stat. Mech. (2006) P07023, eqs. 1-8.
   Engine-neutral: no LAMMPS or LIGGGHTS headers, testable on its own.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_CONTACT_LAW_H
#define GRANWAVE_CONTACT_LAW_H

#include <cmath>

namespace granwave {

struct Vec3 {
  double x, y, z;
};

inline Vec3 operator+(const Vec3 &a, const Vec3 &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3 &a, const Vec3 &b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3 &a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(const Vec3 &a) { return dot(a, a); }

// Coefficients of one type pair (SI units in the paper's scene).
struct ContactParams {
  double kn;        // normal stiffness k (force/length)
  double gamman;    // normal damping gamma0 (mass/time, absolute)
  double kt;        // tangential stiffness (force/length)
  double gammat;    // tangential damping (mass/time, absolute)
  double mus;       // static friction coefficient
  double mud;       // dynamic friction coefficient, mud <= mus
};

// Persistent tangential state of one contact.
struct TangentialState {
  Vec3 spring;     // tangential spring xi (length)
  double sliding;    // 0: static case (1), 1: sliding case (2); a double, so the
                     // state is 4 doubles that the compiler keeps in registers
};

// What the tangential law returns for one step.
struct TangentialResult {
  Vec3 force;              // f_t on particle i (eq. 8)
  TangentialState next;    // xi' and state for the next step (eqs. 6, 7)
};

// Eq. 1: f_n = k delta + gamma0 d(delta)/dt, positive = repulsive.
inline double normal_force(const ContactParams &p, double overlap, double overlap_rate)
{
  return p.kn * overlap + p.gamman * overlap_rate;
}

// Eq. 2: rotate the old spring into the plane normal to n keeping its length;
// zero when its projection vanishes.
inline Vec3 rotate_spring(const Vec3 &spring, const Vec3 &n)
{
  const double len2 = norm2(spring);
  const double s = dot(n, spring);
  const Vec3 proj = spring - s * n;
  const double s2 = s * s;
  // Branch-free, so that a loop over contacts vectorises; each scale is computed
  // with guarded operands and only the one that applies is kept.
  // Small tilt: sqrt(len2/|proj|^2) = (1 - c)^(-1/2) = 1 + c/2 + 3c^2/8 + O(c^3),
  // c = s^2/len2 <= 1e-6: the neglected 5c^3/16 < 1e-18 is below double precision.
  const double c = s2 * (1.0 / (len2 > 0.0 ? len2 : 1.0));    // len2 = 0: proj = 0
  const double series = 1.0 + c * (0.5 + 0.375 * c);
  const double proj2 = norm2(proj);
  const double exact = std::sqrt(len2 / (proj2 > 0.0 ? proj2 : 1.0));
  const double scale = s2 <= 1e-6 * len2 ? series : (proj2 <= 1e-24 * len2 ? 0.0 : exact);
  return scale * proj;
}

// Eq. 4 then eq. 3: relative surface velocity at the contact and its tangential part.
// n points from j to i; omega in rad/time; radii a_i, a_j.
inline Vec3 tangential_velocity(const Vec3 &vi, const Vec3 &vj, const Vec3 &wi, const Vec3 &wj,
                                double ai, double aj, const Vec3 &n)
{
  const Vec3 vij = vi - vj + cross(n, ai * wi + aj * wj);
  return vij - dot(n, vij) * n;
}

// Eq. 5: tangential test force of the spring and the dashpot.
inline Vec3 test_force(const ContactParams &p, const Vec3 &spring, const Vec3 &vt)
{
  return -1.0 * (p.kt * spring + p.gammat * vt);
}

// The Coulomb limit of a state: mus |f_n| when static (1), mud |f_n| when
// sliding (2): sliding lasts while |f_o| > mud |f_n|, after which the static
// limit applies again (stick-slip).  The limits use |f_n|.
inline double coulomb_limit(const ContactParams &p, double sliding, double normal_force_abs)
{
  return (sliding != 0.0 ? p.mud : p.mus) * normal_force_abs;
}

// Eqs. 7, 8, the sliding case: f_t = mud |f_n| t with t = f_o/|f_o|, and the
// spring that gives back exactly that force in eq. 5 (none when kt = 0).
inline void slide(const ContactParams &p, const Vec3 &test, double test2, const Vec3 &vt,
                  double normal_force_abs, Vec3 &force, Vec3 &spring)
{
  const double fd = p.mud * normal_force_abs;
  const Vec3 t = (1.0 / std::sqrt(test2)) * test;
  force = fd * t;                                                        // eq. 8
  spring = p.kt > 0.0 ? (-1.0 / p.kt) * (fd * t + p.gammat * vt) : Vec3{0.0, 0.0, 0.0};    // eq. 7
}

// Eqs. 5, 7, 8 together, for the spring at the time of the force (rotated by
// eq. 2, incremented by eq. 6).  A static contact keeps its spring; a sliding
// one gets eq. 7's, which returns exactly mud |f_n| from eq. 5, so the next
// step's increment decides: a driven contact keeps sliding, one whose drive
// turns back re-sticks at once.
inline TangentialResult tangential_force(const ContactParams &p, const TangentialState &now,
                                         const Vec3 &vt, double normal_force_abs)
{
  const Vec3 test = test_force(p, now.spring, vt);
  const double test2 = norm2(test);
  const double limit = coulomb_limit(p, now.sliding, normal_force_abs);
  if (test2 <= limit * limit) return {test, {now.spring, 0.0}};    // case (1)
  TangentialResult out;
  slide(p, test, test2, vt, normal_force_abs, out.force, out.next.spring);    // case (2)
  out.next.sliding = 1.0;
  return out;
}

// One step for an integrator that evaluates forces at time t with the
// half-step velocities v(t - dt/2) of velocity Verlet (LAMMPS): v_t belongs to
// the step that ends at t, so its eq. 6 increment is added to the stored spring
// (already rotated by eq. 2) before eq. 5; next.spring is the spring at t (eq. 7
// when sliding).  Adding it after eq. 5, in the order the paper lists the
// equations, would give the force of the spring one step late, a lag that pumps
// energy into every stuck contact (growth rate ~ dt omega^2).  dt = 0 gives the
// force of the stored spring, as at the setup of a run (full-step velocities).
inline TangentialResult tangential_force_half_step(const ContactParams &p,
                                                   const TangentialState &stored, const Vec3 &vt,
                                                   double normal_force_abs, double dt)
{
  return tangential_force(p, {stored.spring + dt * vt, stored.sliding}, vt, normal_force_abs);
}

// A batch of contacts in structure-of-arrays form, for evaluating the law of
// tangential_force_half_step() over many contacts in one vectorised loop.
template <int N> struct ContactBatch {
  // in: branch x_i - x_j, a_i + a_j, v_i - v_j, w = a_i omega_i + a_j omega_j
  alignas(64) double dx[N], dy[N], dz[N], radsum[N];
  alignas(64) double vx[N], vy[N], vz[N], wx[N], wy[N], wz[N];
  // in: stored spring and state; out: spring at t and state for the next step
  alignas(64) double sx[N], sy[N], sz[N], sliding[N];
  // out: overlap, total force on i (eq. 1 + eq. 5 or 8), n x f_t (torques, eq. 4)
  alignas(64) double overlap[N], fx[N], fy[N], fz[N], tx[N], ty[N], tz[N];
};

// Eqs. 1-8 for contacts [0, count) of a batch, one set of coefficients, with
// the half-step order of tangential_force_half_step(); spring = false: kt = 0,
// no spring (the dashpot law).  Both Coulomb cases are computed and one kept.
// Inlined always, so that it is compiled for the instruction set of its caller.
#if defined(__GNUC__)
#define GRANWAVE_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GRANWAVE_ALWAYS_INLINE inline
#endif
template <bool SPRING, int N>
GRANWAVE_ALWAYS_INLINE void batch_force(const ContactParams &law, ContactBatch<N> &b, int count, double dt)
{
  const ContactParams p = law;    // a local copy: its fields stay in registers
  // vectorised by GCC -O3 with -fno-trapping-math (the guarded operands above
  // make the unused case harmless, so it may be computed for every contact)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
  for (int k = 0; k < count; k++) {
    const double rsq = b.dx[k] * b.dx[k] + b.dy[k] * b.dy[k] + b.dz[k] * b.dz[k];
    const double rsqinv = 1.0 / rsq;
    const double r = std::sqrt(rsq);
    const double rinv = r * rsqinv;
    const Vec3 n = {b.dx[k] * rinv, b.dy[k] * rinv, b.dz[k] * rinv};
    const double overlap = b.radsum[k] - r;
    const Vec3 vrel = {b.vx[k], b.vy[k], b.vz[k]};
    const double vn = dot(vrel, n);
    const double fn = normal_force(p, overlap, -vn);    // eq. 1
    const Vec3 vt = (vrel - vn * n) + cross(n, {b.wx[k], b.wy[k], b.wz[k]});    // eqs. 3-4
    const Vec3 spring = SPRING ? rotate_spring({b.sx[k], b.sy[k], b.sz[k]}, n) + dt * vt
                               : Vec3{0.0, 0.0, 0.0};    // eqs. 2, 6
    const double fn_abs = std::fabs(fn);
    const Vec3 test = test_force(p, spring, vt);    // eq. 5
    const double test2 = norm2(test);
    const double limit = coulomb_limit(p, b.sliding[k], fn_abs);
    const bool sliding = test2 > limit * limit;
    Vec3 fslide, sslide;
    slide(p, test, sliding ? test2 : 1.0, vt, fn_abs, fslide, sslide);    // eqs. 7, 8
    const Vec3 ft = {sliding ? fslide.x : test.x, sliding ? fslide.y : test.y,
                     sliding ? fslide.z : test.z};
    b.overlap[k] = overlap;
    b.fx[k] = fn * n.x + ft.x;
    b.fy[k] = fn * n.y + ft.y;
    b.fz[k] = fn * n.z + ft.z;
    const Vec3 nxf = cross(n, ft);
    b.tx[k] = nxf.x;
    b.ty[k] = nxf.y;
    b.tz[k] = nxf.z;
    b.sx[k] = sliding ? sslide.x : spring.x;
    b.sy[k] = sliding ? sslide.y : spring.y;
    b.sz[k] = sliding ? sslide.z : spring.z;
    b.sliding[k] = sliding ? 1.0 : 0.0;
  }
}

// Two-particle contact duration and restitution (paper section 2.1).
struct CollisionTimes {
  double omega;          // sqrt(k/m_ij - eta0^2), 0 if overdamped
  double duration;       // t_c = pi/omega (infinite if overdamped)
  double restitution;    // r = exp(-eta0 t_c)
};

inline CollisionTimes collision_times(double kn, double gamman, double reduced_mass)
{
  const double eta0 = gamman / (2.0 * reduced_mass);
  const double w2 = kn / reduced_mass - eta0 * eta0;
  if (w2 <= 0.0) return {0.0, INFINITY, 0.0};
  const double w = std::sqrt(w2);
  const double tc = M_PI / w;
  return {w, tc, std::exp(-eta0 * tc)};
}

}    // namespace granwave

#endif
