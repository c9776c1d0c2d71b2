// Unit tests of the engine-neutral contact law (Mouraille & Luding 2006, eqs. 1-8).
#include "contact_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace granwave;

namespace {
// Paper section 2.2: a = 1 mm, rho0 = 2000 kg/m^3, k = 1e5 N/m.
const double kRadius = 1e-3;
const double kMass = 2000.0 * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius;    // 8.3776e-6 kg
const double kStiff = 1e5;
const double kEps = 1e-12;    // relative round-off allowance for a few flops

ContactParams params(double kt, double gammat, double mus, double mud)
{
  return {kStiff, 0.0, kt, gammat, mus, mud};
}
}    // namespace

TEST(NormalForce, Eq1SpringAndDashpot)
{
  ContactParams p = {kStiff, 0.1, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(normal_force(p, 2e-6, 0.0), 0.2);
  EXPECT_NEAR(normal_force(p, 2e-6, -3.0), -0.1, 1e-15);    // separating: dashpot pulls (round-off of 1e5*2e-6)
}

TEST(CollisionTimes, PaperSection21Numbers)
{
  // m_ij = m/2; tc = pi/sqrt(k/m_ij) = 2.0333e-5 s (paper section 2.2, 4 digits given).
  const CollisionTimes elastic = collision_times(kStiff, 0.0, kMass / 2);
  EXPECT_NEAR(elastic.duration, 2.0333e-5, 0.5e-9);
  EXPECT_DOUBLE_EQ(elastic.restitution, 1.0);
  // gamma0 = 0.1 kg/s: tc = 2.039e-5 s, r = 0.784 (figure 3 caption, README numbers; 3-4 digits).
  const CollisionTimes damped = collision_times(kStiff, 0.1, kMass / 2);
  EXPECT_NEAR(damped.duration, 2.039e-5, 0.5e-8);
  EXPECT_NEAR(damped.restitution, 0.784, 0.5e-3);
  // overdamped: no oscillation
  EXPECT_EQ(collision_times(kStiff, 10.0, kMass / 2).omega, 0.0);
}

TEST(RotateSpring, Eq2KeepsLengthInTangentialPlane)
{
  const Vec3 n = {0.0, 0.6, 0.8};
  const Vec3 xi = {1e-6, 2e-6, -0.5e-6};
  const Vec3 r = rotate_spring(xi, n);
  EXPECT_NEAR(std::sqrt(norm2(r)), std::sqrt(norm2(xi)), kEps * 1e-6);
  EXPECT_NEAR(dot(r, n), 0.0, kEps * 1e-6);
  // direction of the projection, not of the old spring
  const Vec3 proj = xi - dot(n, xi) * n;
  EXPECT_NEAR(norm2(cross(r, proj)), 0.0, 1e-30);
}

TEST(RotateSpring, VanishingProjectionGivesZero)
{
  const Vec3 n = {0.0, 0.0, 1.0};
  const Vec3 r = rotate_spring({0.0, 0.0, 3e-6}, n);
  EXPECT_EQ(norm2(r), 0.0);
  const Vec3 zero = rotate_spring({0.0, 0.0, 0.0}, n);
  EXPECT_EQ(norm2(zero), 0.0);
}

TEST(TangentialVelocity, Eq4SurfaceVelocity)
{
  // i above j along z; rolling without slipping: v_i - v_j + a n x (w_i + w_j) = 0
  const Vec3 n = {0.0, 0.0, 1.0};
  const Vec3 w = {0.0, 5.0, 0.0};
  const Vec3 vi = {kRadius * 10.0, 0.0, 0.0};    // n x (2 a w) = (-2 a w_y, 0, 0) = (-10 a, 0, 0)
  // (the engines pass v_i - v_j, its normal part and w = a_i w_i + a_j w_j)
  const Vec3 vt = surface_tangential_velocity(vi, dot(vi, n), n, kRadius * w + kRadius * w);
  EXPECT_NEAR(vt.x, 0.0, 1e-15);
  // normal relative velocity is removed (eq. 3)
  const Vec3 vrel = {1.0, 2.0, 3.0};
  const Vec3 vt2 = surface_tangential_velocity(vrel, dot(vrel, n), n, {0, 0, 0});
  EXPECT_DOUBLE_EQ(vt2.z, 0.0);
  EXPECT_DOUBLE_EQ(vt2.x, 1.0);
  EXPECT_DOUBLE_EQ(vt2.y, 2.0);
}

TEST(TangentialForce, StaticCaseEq5Eq6)
{
  // eq. 6 first (the spring at the time of the force), then eq. 5
  const ContactParams p = params(2e4, 0.01, 0.5, 0.3);
  const TangentialState s = {{1e-6, 0.0, 0.0}, false};
  const Vec3 vt = {0.0, 1e-3, 0.0};
  const double dt = 4e-7;
  const TangentialResult r = tangential_force_half_step(p, s, vt, 1.0, dt);
  EXPECT_FALSE(r.next.sliding);
  EXPECT_DOUBLE_EQ(r.force.x, -2e4 * 1e-6);
  EXPECT_DOUBLE_EQ(r.force.y, -2e4 * (dt * 1e-3) - 0.01 * 1e-3);
  EXPECT_DOUBLE_EQ(r.next.spring.x, 1e-6);
  EXPECT_DOUBLE_EQ(r.next.spring.y, dt * 1e-3);
  // dt = 0 (setup of a run): the force of the stored spring, the spring kept
  const TangentialResult r0 = tangential_force_half_step(p, s, vt, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(r0.force.y, -0.01 * 1e-3);
  EXPECT_DOUBLE_EQ(r0.next.spring.y, 0.0);
}

TEST(TangentialForce, SlidingCaseEq7Eq8)
{
  const ContactParams p = params(2e4, 0.01, 0.5, 0.3);
  const double fn = 1.0;
  const TangentialState s = {{-1e-4, 0.0, 0.0}, false};    // |f_o| = 2 N > mus fn = 0.5 N
  const Vec3 vt = {0.0, 2.0, 0.0};
  const TangentialResult r = tangential_force_half_step(p, s, vt, fn, 4e-7);
  EXPECT_TRUE(r.next.sliding);
  EXPECT_NEAR(std::sqrt(norm2(r.force)), 0.3 * fn, kEps);    // mud fn, not mus fn
  // eq. 7: inserting xi' into eq. 5 returns exactly the dynamic limit along t
  const Vec3 f_again = -1.0 * (p.kt * r.next.spring + p.gammat * vt);
  EXPECT_NEAR(f_again.x, r.force.x, kEps);
  EXPECT_NEAR(f_again.y, r.force.y, kEps);
  EXPECT_NEAR(f_again.z, r.force.z, kEps);
}

TEST(TangentialForce, StickSlipHysteresis)
{
  // Drive the spring directly: static up to mus fn, slide at mud fn while
  // |f_o| > mud fn, re-stick once |f_o| <= mud fn with the limit mus fn again.
  const ContactParams p = params(1e4, 0.0, 0.5, 0.3);
  const double fn = 2.0;
  auto at = [&](double spring_force, double sliding) {
    TangentialState st = {{-spring_force / p.kt, 0, 0}, sliding};
    return tangential_force(p, st, {0, 0, 0}, fn);
  };
  EXPECT_FALSE(at(0.99, false).next.sliding);          // below mus fn = 1.0
  EXPECT_DOUBLE_EQ(at(0.99, false).force.x, 0.99);
  EXPECT_TRUE(at(1.01, false).next.sliding);           // above mus fn
  EXPECT_NEAR(at(1.01, false).force.x, 0.6, kEps);     // drops to mud fn
  EXPECT_TRUE(at(0.61, true).next.sliding);            // sliding stays above mud fn
  EXPECT_NEAR(at(0.61, true).force.x, 0.6, kEps);
  EXPECT_FALSE(at(0.59, true).next.sliding);           // re-stick below mud fn
  EXPECT_DOUBLE_EQ(at(0.59, true).force.x, 0.59);
  EXPECT_FALSE(at(0.9, false).next.sliding);           // static again: limit mus fn
}

TEST(TangentialForce, TiltedSpringRotatedThenIncremented)
{
  // A stored spring (3, 0, 4) um under a normal that is now z: eq. 2 keeps its
  // length 5 um along the projection x; eq. 6 then adds v_t dt along y; the
  // force is eq. 5 of that spring (static: far below mus fn).
  const ContactParams p = params(2e4, 0.01, 0.5, 0.3);
  const Vec3 n = {0.0, 0.0, 1.0};
  const Vec3 rotated = rotate_spring({3e-6, 0.0, 4e-6}, n);
  EXPECT_NEAR(rotated.x, 5e-6, kEps * 5e-6);
  EXPECT_EQ(rotated.y, 0.0);
  EXPECT_EQ(rotated.z, 0.0);
  const Vec3 vt = {0.0, 1e-3, 0.0};
  const double dt = 1e-7;
  const TangentialResult r = tangential_force_half_step(p, {rotated, 0.0}, vt, 10.0, dt);
  EXPECT_FALSE(r.next.sliding);
  EXPECT_NEAR(r.force.x, -2e4 * 5e-6, kEps * 0.1);
  EXPECT_NEAR(r.force.y, -2e4 * 1e-10 - 0.01 * 1e-3, kEps * 1e-5);
  EXPECT_EQ(r.force.z, 0.0);
  EXPECT_NEAR(r.next.spring.y, 1e-10, kEps * 1e-10);
}

TEST(TangentialForce, StaticAtExactlyTheStaticLimit)
{
  // |f_o| = mus fn exactly: kt 1e4 N/m x 1e-4 m rounds to 1 N (asserted), and
  // mus fn = 0.5 x 2 N = 1 N; case (1) holds with equality: static
  const ContactParams p = params(1e4, 0.0, 0.5, 0.25);
  const TangentialResult r = tangential_force(p, {{-1e-4, 0.0, 0.0}, 0.0}, {0, 0, 0}, 2.0);
  ASSERT_EQ(1e4 * 1e-4, 1.0);
  EXPECT_FALSE(r.next.sliding);
  EXPECT_EQ(r.force.x, 1.0);
}

TEST(TangentialForce, CornerCasesStayFinite)
{
  const double nan_check_dt = 4e-7;
  const Vec3 zero = {0, 0, 0};
  // |f_n| = 0 with a stretched spring: slides with zero force
  TangentialResult r = tangential_force_half_step(params(1e4, 0.1, 0.5, 0.5), {{1e-6, 0, 0}, false}, {1, 0, 0}, 0.0, nan_check_dt);
  EXPECT_TRUE(std::isfinite(r.next.spring.x) && std::isfinite(r.force.x));
  EXPECT_EQ(r.force.x, 0.0);
  // mu = 0, kt = 0 (the paper's friction sweep has kt = 0): no force, spring zero
  r = tangential_force_half_step(params(0.0, 0.0, 0.0, 0.0), {zero, false}, {1, 0, 0}, 1.0, nan_check_dt);
  EXPECT_EQ(norm2(r.force), 0.0);
  // kt = 0 sliding: no division by kt
  r = tangential_force_half_step(params(0.0, 1.0, 0.1, 0.1), {zero, false}, {1, 0, 0}, 1.0, nan_check_dt);
  EXPECT_TRUE(r.next.sliding);
  EXPECT_EQ(norm2(r.next.spring), 0.0);
  EXPECT_NEAR(r.force.x, -0.1, kEps);
  // zero relative velocity and zero spring: static, zero force
  r = tangential_force_half_step(params(1e4, 1.0, 0.5, 0.5), {zero, false}, zero, 0.0, nan_check_dt);
  EXPECT_FALSE(r.next.sliding);
  EXPECT_EQ(norm2(r.force), 0.0);
}

// The batched, branch-free law (used by the frictional force loop) against the
// scalar one: eq. 1 + tangential_force_half_step() for each contact, including
// sliding and static states, degenerate springs and a zero normal force.
namespace {
constexpr int kBatch = 64;
using BatchFn = void (*)(bool, const ContactParams &, ContactBatch<kBatch> &, int, double);
void batch_baseline(bool spring, const ContactParams &p, ContactBatch<kBatch> &b, int n, double dt)
{
  if (spring) batch_force<true>(p, b, n, dt); else batch_force<false>(p, b, n, dt);
}
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// the instruction set of the plugin's run-time chosen force loop (eval_v3)
__attribute__((target("avx2,fma"))) void batch_avx2(bool spring, const ContactParams &p,
                                                    ContactBatch<kBatch> &b, int n, double dt)
{
  if (spring) batch_force<true>(p, b, n, dt); else batch_force<false>(p, b, n, dt);
}
// and of the AVX-512 loop (eval_v4; GRANWAVE_TARGET_AVX512 of pair_gran_hooke_stickslip.h)
__attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,avx512cd,avx2,fma,prefer-vector-width=512")))
void batch_avx512(bool spring, const ContactParams &p, ContactBatch<kBatch> &b, int n, double dt)
{
  if (spring) batch_force<true>(p, b, n, dt); else batch_force<false>(p, b, n, dt);
}
#endif

void expect_batch_equals_scalar_law(BatchFn batch)
{
  const int count = 61;    // not a multiple of a vector width: the remainder loop too
  const double dt = 3e-7;
  const double dc = 2.0 * kRadius * (1.0 - 1e-3);
  for (const bool spring_law : {true, false}) {
    const ContactParams p = spring_law ? ContactParams{kStiff, 0.05, 2e4, 0.01, 0.5, 0.4}
                                       : ContactParams{kStiff, 0.05, 0.0, 10.0, 0.5, 0.4};
    ContactBatch<kBatch> b;
    unsigned seed = 12345u;
    auto uniform = [&seed]() {    // LCG in [-1, 1)
      seed = seed * 1664525u + 1013904223u;
      return 2.0 * (seed >> 8) / 16777216.0 - 1.0;
    };
    for (int k = 0; k < count; k++) {
      Vec3 dir = {uniform(), uniform(), uniform()};
      dir = (1.0 / std::sqrt(norm2(dir))) * dir;
      const double r = k == 7 ? 2.0 * kRadius : dc * (1.0 + 1e-4 * uniform());    // k = 7: f_n = 0
      b.dx[k] = r * dir.x;
      b.dy[k] = r * dir.y;
      b.dz[k] = r * dir.z;
      b.radsum[k] = 2.0 * kRadius;
      b.vx[k] = 0.01 * uniform();
      b.vy[k] = 0.01 * uniform();
      b.vz[k] = 0.01 * uniform();
      b.wx[k] = 1e-5 * uniform();
      b.wy[k] = 1e-5 * uniform();
      b.wz[k] = 1e-5 * uniform();
      // springs up to ~2x the Coulomb length mus kn delta / kt = 5e-6, some tilted
      Vec3 s = {1e-5 * uniform(), 1e-5 * uniform(), 1e-5 * uniform()};
      // most tangential up to a tilt of 1e-4 rad (the vectorised pass), every 4th tilted
      if (k % 4 != 1) s = s - (dot(s, dir) - 1e-4 * std::sqrt(norm2(s))) * dir;
      if (k == 11) s = {0.0, 0.0, 0.0};
      if (k == 13) s = 1e-6 * dir;    // parallel to n: eq. 2 projection vanishes
      b.stored[4 * k] = s.x;
      b.stored[4 * k + 1] = s.y;
      b.stored[4 * k + 2] = s.z;
      b.stored[4 * k + 3] = (k % 3 == 0) ? 1.0 : 0.0;
    }
    const ContactBatch<kBatch> in = b;
    batch(spring_law, p, b, count, dt);
    // padded to whole 8-wide vectors (the AVX-512 loop): the same results for the
    // contacts, the tail slots those of contact 0 (every lane is one contact's law)
    ContactBatch<kBatch> padded = in;
    const int whole = batch_pad<8, true>(padded, count);
    EXPECT_EQ(whole % 8, 0);
    EXPECT_GE(whole, count);
    EXPECT_LT(whole - count, 8);
    batch(spring_law, p, padded, whole, dt);
    for (int k = 0; k < whole; k++) {
      const int same = k < count ? k : 0;
      EXPECT_NEAR(padded.fx[k], b.fx[same], kEps * kStiff * 2e-6) << k;
      EXPECT_NEAR(padded.tz[k], b.tz[same], kEps * kStiff * 2e-6) << k;
      EXPECT_NEAR(padded.next[4 * k], b.next[4 * same], kEps * 1e-5) << k;
      EXPECT_EQ(padded.next[4 * k + 3], b.next[4 * same + 3]) << k;
    }
    // eq. 1 alone (the frictionless loop) likewise
    ContactBatch<kBatch> normal = in, normal_padded = in;
    batch_normal_force(p, normal, count);
    const int whole_normal = batch_pad<8, false>(normal_padded, count);
    EXPECT_EQ(whole_normal, whole);
    batch_normal_force(p, normal_padded, whole_normal);
    for (int k = 0; k < whole_normal; k++) {
      const int same = k < count ? k : 0;
      EXPECT_NEAR(normal_padded.fz[k], normal.fz[same], kEps * kStiff * 2e-6) << k;
      EXPECT_NEAR(normal_padded.overlap[k], normal.overlap[same], kEps * kRadius) << k;
    }
    int slid = 0, stuck = 0, vectorised = 0;
    for (int k = 0; k < count; k++) {
      const Vec3 del = {in.dx[k], in.dy[k], in.dz[k]};
      const double r = std::sqrt(norm2(del));
      const Vec3 n = (1.0 / r) * del;
      const Vec3 vrel = {in.vx[k], in.vy[k], in.vz[k]};
      const double vn = dot(vrel, n);
      const double fn = normal_force(p, in.radsum[k] - r, -vn);
      const Vec3 vt = (vrel - vn * n) + cross(n, {in.wx[k], in.wy[k], in.wz[k]});
      const Vec3 stored = spring_law ? rotate_spring({in.stored[4 * k], in.stored[4 * k + 1], in.stored[4 * k + 2]}, n) : Vec3{0, 0, 0};
      // the dashpot law (kt = 0) keeps no spring: no eq. 6 increment
      const TangentialResult t = tangential_force_half_step(p, {stored, in.stored[4 * k + 3]}, vt,
                                                            std::fabs(fn), spring_law ? dt : 0.0);
      const Vec3 force = fn * n + t.force;
      const Vec3 nxf = cross(n, t.force);
      const double fscale = kStiff * 2e-6, sscale = 1e-5;
      EXPECT_NEAR(b.overlap[k], in.radsum[k] - r, kEps * kRadius) << k;
      EXPECT_NEAR(b.fx[k], force.x, kEps * fscale) << k;
      EXPECT_NEAR(b.fy[k], force.y, kEps * fscale) << k;
      EXPECT_NEAR(b.fz[k], force.z, kEps * fscale) << k;
      EXPECT_NEAR(b.tx[k], nxf.x, kEps * fscale) << k;
      EXPECT_NEAR(b.ty[k], nxf.y, kEps * fscale) << k;
      EXPECT_NEAR(b.tz[k], nxf.z, kEps * fscale) << k;
      EXPECT_NEAR(b.next[4 * k], t.next.spring.x, kEps * sscale) << k;
      EXPECT_NEAR(b.next[4 * k + 1], t.next.spring.y, kEps * sscale) << k;
      EXPECT_NEAR(b.next[4 * k + 2], t.next.spring.z, kEps * sscale) << k;
      EXPECT_EQ(b.next[4 * k + 3], t.next.sliding) << k;
      EXPECT_TRUE(std::isfinite(b.fx[k] + b.fy[k] + b.fz[k] + b.next[4 * k] + b.next[4 * k + 1] + b.next[4 * k + 2])) << k;
      // the one contact step of the scalar loop, single() and the rare pass: the same law
      const ContactInput ci = {del, norm2(del), in.radsum[k], vrel, {in.wx[k], in.wy[k], in.wz[k]}};
      const TangentialState st = {spring_law ? Vec3{in.stored[4 * k], in.stored[4 * k + 1], in.stored[4 * k + 2]} : Vec3{0, 0, 0},
                                 in.stored[4 * k + 3]};
      const ContactStep cs = spring_law ? contact_step<SPRING_FRICTION>(p, ci, st, dt)
                                        : contact_step<DASHPOT_FRICTION>(p, ci, st, dt);
      EXPECT_NEAR(cs.force.x, force.x, kEps * fscale) << k;
      EXPECT_NEAR(cs.force.y, force.y, kEps * fscale) << k;
      EXPECT_NEAR(cs.force.z, force.z, kEps * fscale) << k;
      EXPECT_NEAR(cs.nxf.x, nxf.x, kEps * fscale) << k;
      EXPECT_NEAR(cs.nxf.z, nxf.z, kEps * fscale) << k;
      EXPECT_NEAR(cs.next.spring.x, t.next.spring.x, kEps * sscale) << k;
      EXPECT_NEAR(cs.next.spring.y, t.next.spring.y, kEps * sscale) << k;
      EXPECT_NEAR(cs.next.spring.z, t.next.spring.z, kEps * sscale) << k;
      EXPECT_EQ(cs.next.sliding, t.next.sliding) << k;
      (t.next.sliding != 0.0 ? slid : stuck)++;
      vectorised += !b.rare[k];
    }
    // both passes of batch_force are exercised
    EXPECT_GT(vectorised, 5);
    EXPECT_GT(count - vectorised, 5);
    // both Coulomb cases are exercised
    EXPECT_GT(slid, 5);
    EXPECT_GT(stuck, 5);
  }
}
}    // namespace

TEST(History, LayoutRoundTripAndPartner)
{
  // spring model: xi in slots 0..2, the state in slot 3; dashpot model: the state alone
  double h[4] = {0, 0, 0, 0};
  const TangentialState s = {{1e-6, -2e-6, 3e-6}, 1.0};
  ASSERT_EQ(history_size(SPRING_FRICTION), 4);
  store_history<SPRING_FRICTION>(h, s);
  EXPECT_EQ(h[0], 1e-6);
  EXPECT_EQ(h[2], 3e-6);
  EXPECT_EQ(h[3], 1.0);
  const TangentialState back = load_history<SPRING_FRICTION>(h);
  EXPECT_EQ(back.spring.y, -2e-6);
  EXPECT_EQ(back.sliding, 1.0);
  double p[4];
  partner_history(h, p, 4);    // (j, i): -xi, the same state
  EXPECT_EQ(p[0], -1e-6);
  EXPECT_EQ(p[1], 2e-6);
  EXPECT_EQ(p[3], 1.0);
  double d[1] = {0.0};
  ASSERT_EQ(history_size(DASHPOT_FRICTION), 1);
  store_history<DASHPOT_FRICTION>(d, s);
  EXPECT_EQ(d[0], 1.0);
  EXPECT_EQ(load_history<DASHPOT_FRICTION>(d).sliding, 1.0);
  EXPECT_EQ(norm2(load_history<DASHPOT_FRICTION>(d).spring), 0.0);
  EXPECT_EQ(history_size(FRICTIONLESS), 0);
  // as a batch record (spring x, y, z, state): copied whole; the dashpot state to slot 3
  double record[4] = {0, 0, 0, 0}, h2[4];
  load_history<SPRING_FRICTION>(h, record);
  EXPECT_EQ(record[1], -2e-6);
  EXPECT_EQ(record[3], 1.0);
  store_history<SPRING_FRICTION>(h2, record);
  EXPECT_EQ(h2[2], 3e-6);
  EXPECT_EQ(h2[3], 1.0);
  double r2[4] = {0, 0, 0, 0};
  load_history<DASHPOT_FRICTION>(d, r2);
  EXPECT_EQ(r2[3], 1.0);
  d[0] = 0.0;
  store_history<DASHPOT_FRICTION>(d, r2);
  EXPECT_EQ(d[0], 1.0);
}

TEST(ContactStep, FrictionlessIsEq1Alone)
{
  // head-on: f_n = k delta + gamma0 d(delta)/dt along n, no tangential force
  const ContactParams p = {kStiff, 0.1, 0.0, 0.0, 0.0, 0.0};
  const double delta = 2e-6, r = 2.0 * kRadius - delta;
  const ContactInput in = {{0.0, 0.0, r}, r * r, 2.0 * kRadius, {0.3, 0.0, -0.01}, {0.0, 0.0, 0.0}};
  const ContactStep c = contact_step<FRICTIONLESS>(p, in, {{0, 0, 0}, 0.0}, 3e-7);
  EXPECT_NEAR(c.k.overlap, delta, kEps * kRadius);
  EXPECT_NEAR(c.force.z, kStiff * delta + 0.1 * 0.01, kEps * kStiff * delta);    // approaching at 0.01 m/s
  EXPECT_EQ(c.force.x, 0.0);
  EXPECT_EQ(norm2(c.nxf), 0.0);
}

TEST(BatchForce, EqualsScalarLawContactByContact) { expect_batch_equals_scalar_law(batch_baseline); }

TEST(BatchForce, AVX2VariantEqualsScalarLaw)
{
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma"))
    GTEST_SKIP() << "this CPU has no AVX2/FMA: the plugin uses the baseline loop";
  expect_batch_equals_scalar_law(batch_avx2);
#else
  GTEST_SKIP() << "no AVX2 variant with this compiler";
#endif
}

TEST(BatchForce, AVX512VariantEqualsScalarLaw)
{
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  // the flags the plugin asks for before it chooses the AVX-512 loop (cpu_has_avx512)
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma") || !__builtin_cpu_supports("avx512f") ||
      !__builtin_cpu_supports("avx512dq") || !__builtin_cpu_supports("avx512vl") ||
      !__builtin_cpu_supports("avx512bw") || !__builtin_cpu_supports("avx512cd"))
    GTEST_SKIP() << "this CPU lacks AVX-512 (F, DQ, VL, BW, CD): the plugin uses the AVX2 or the baseline loop";
  expect_batch_equals_scalar_law(batch_avx512);
#else
  GTEST_SKIP() << "no AVX-512 variant with this compiler";
#endif
}

// batch_force's hint (mostly_rare: the last batch had a quarter or more of its contacts
// sliding or of large tilt) starts a batch with batch_force_general instead of the common
// pass.  The general pass gives a common contact the common pass's operations, and the
// rare ones go to the scalar law when they are under a quarter either way: the results
// must be the same bit for bit with or without the hint, for a batch of no rare contacts,
// of a few (3 of 61) and of many (the tilted quarter and the sliding), with the hint each
// returns (4 rare >= count) the same too.  Linear law (spring and dashpot) and Hertz.
// The batch is padded to whole 8-wide vectors, as the force loops pass it (batch_pad):
// a narrow epilogue of the two passes may contract another product into an FMA.
namespace {
template <class Law>
using HintedFn = void (*)(bool, const typename Law::Params &, ContactBatch<kBatch> &, int, double, bool &);
template <class Law>
void hinted_baseline(bool spring, const typename Law::Params &p, ContactBatch<kBatch> &b, int n, double dt, bool &h)
{
  if (spring) batch_force<true, Law>(p, b, n, dt, h); else batch_force<false, Law>(p, b, n, dt, h);
}
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
template <class Law>
__attribute__((target("avx2,fma"))) void hinted_avx2(bool spring, const typename Law::Params &p,
                                                     ContactBatch<kBatch> &b, int n, double dt, bool &h)
{
  if (spring) batch_force<true, Law>(p, b, n, dt, h); else batch_force<false, Law>(p, b, n, dt, h);
}
template <class Law>
__attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,avx512cd,avx2,fma,prefer-vector-width=512")))
void hinted_avx512(bool spring, const typename Law::Params &p, ContactBatch<kBatch> &b, int n, double dt, bool &h)
{
  if (spring) batch_force<true, Law>(p, b, n, dt, h); else batch_force<false, Law>(p, b, n, dt, h);
}
#endif

enum class Rare { none, few, many };
// contacts near 2a (1 - 1e-3) in random directions; springs tangential and at a tenth of
// the Coulomb length (sticking) unless many: then every 4th tilted and up to 2x it
// (sliding), or few: contacts 5, 17 and 29 alone at 10x it
void fill_batch(ContactBatch<kBatch> &b, int count, Rare rare)
{
  unsigned seed = 987u;
  auto uniform = [&seed]() {
    seed = seed * 1664525u + 1013904223u;
    return 2.0 * (seed >> 8) / 16777216.0 - 1.0;
  };
  const double dc = 2.0 * kRadius * (1.0 - 1e-3);
  for (int k = 0; k < count; k++) {
    Vec3 dir = {uniform(), uniform(), uniform()};
    dir = (1.0 / std::sqrt(norm2(dir))) * dir;
    const double r = dc * (1.0 + 1e-4 * uniform());
    b.dx[k] = r * dir.x, b.dy[k] = r * dir.y, b.dz[k] = r * dir.z;
    b.radsum[k] = 2.0 * kRadius;
    b.rr[k] = kRadius * kRadius, b.mm[k] = kMass * kMass, b.ms[k] = 2.0 * kMass;
    const double vscale = rare == Rare::many ? 10.0 : 1e-7;    // the dashpot law slides on v_t alone
    b.vx[k] = vscale * uniform(), b.vy[k] = vscale * uniform(), b.vz[k] = vscale * uniform();
    b.wx[k] = 1e-3 * vscale * uniform(), b.wy[k] = 1e-3 * vscale * uniform(), b.wz[k] = 1e-3 * vscale * uniform();
    const bool big = rare == Rare::many || (rare == Rare::few && (k == 5 || k == 17 || k == 29));
    Vec3 s = {uniform(), uniform(), uniform()};
    s = (rare == Rare::many ? 1e-5 : big ? 5e-5 : 5e-7) * s;
    if (rare != Rare::many || k % 4 != 1) s = s - dot(s, dir) * dir;
    b.stored[4 * k] = s.x, b.stored[4 * k + 1] = s.y, b.stored[4 * k + 2] = s.z;
    b.stored[4 * k + 3] = (rare == Rare::many && k % 3 == 0) ? 1.0 : 0.0;
    if (rare == Rare::few && big && k == 29) b.vx[k] = 1.0;    // the dashpot law: one sliding on v_t
  }
}

template <class Law>
void expect_hint_keeps_results(HintedFn<Law> batch, const typename Law::Params &spring_p,
                               const typename Law::Params &dashpot_p)
{
  const int count = 61;
  const double dt = 3e-7;
  for (const bool spring : {true, false}) {
    for (const Rare rare : {Rare::none, Rare::few, Rare::many}) {
      ContactBatch<kBatch> cold, warm;
      fill_batch(cold, count, rare);
      const int padded = batch_pad<8, true, Law::PAIR>(cold, count);
      warm = cold;
      bool cold_hint = false, warm_hint = true;
      batch(spring, spring ? spring_p : dashpot_p, cold, padded, dt, cold_hint);
      batch(spring, spring ? spring_p : dashpot_p, warm, padded, dt, warm_hint);
      int n_rare = 0;
      for (int k = 0; k < padded; k++) n_rare += cold.rare[k];
      const char *what = rare == Rare::none ? "none" : rare == Rare::few ? "few" : "many";
      SCOPED_TRACE(::testing::Message() << (spring ? "spring " : "dashpot ") << what << " rare: " << n_rare);
      EXPECT_EQ(cold_hint, 4 * n_rare >= padded);
      EXPECT_EQ(warm_hint, cold_hint);
      if (spring && rare == Rare::none) EXPECT_EQ(n_rare, 0);
      if (spring && rare == Rare::few) EXPECT_EQ(n_rare, 3);    // the scalar law after the general pass
      if (rare == Rare::many) EXPECT_GE(4 * n_rare, padded);
      for (int k = 0; k < padded; k++) {
        EXPECT_EQ(warm.rare[k], cold.rare[k]) << k;
        for (const auto field : {&ContactBatch<kBatch>::overlap, &ContactBatch<kBatch>::fx,
                                 &ContactBatch<kBatch>::fy, &ContactBatch<kBatch>::fz, &ContactBatch<kBatch>::tx,
                                 &ContactBatch<kBatch>::ty, &ContactBatch<kBatch>::tz})
          EXPECT_EQ(std::memcmp(&(warm.*field)[k], &(cold.*field)[k], sizeof(double)), 0)
              << k << ": " << (warm.*field)[k] << " " << (cold.*field)[k];
        EXPECT_EQ(std::memcmp(&warm.next[4 * k], &cold.next[4 * k], 4 * sizeof(double)), 0) << k;
        if (Law::PAIR) {
          EXPECT_EQ(std::memcmp(&warm.rate2[k], &cold.rate2[k], sizeof(double)), 0) << k;
          EXPECT_EQ(std::memcmp(&warm.contact_radius[k], &cold.contact_radius[k], sizeof(double)), 0) << k;
        }
      }
    }
  }
}
const ContactParams kLinearSpring = {kStiff, 0.05, 2e4, 0.01, 0.5, 0.4};
const ContactParams kLinearDashpot = {kStiff, 0.05, 0.0, 10.0, 0.5, 0.4};
// Hertz-Mindlin (R_ij, m_ij and the contact rate made by the general pass when first)
const HertzParams kHertzSpring = hertz_prepared({1e10, 0.8, 5e9, 0.5, 0.5, 0.4});
const HertzParams kHertzDashpot = hertz_prepared({1e10, 0.8, 0.0, 0.5, 0.5, 0.4});
}    // namespace

TEST(BatchForce, HintGivesTheSameResultsBitForBit)
{
  expect_hint_keeps_results<LinearLaw>(hinted_baseline<LinearLaw>, kLinearSpring, kLinearDashpot);
  expect_hint_keeps_results<HertzLaw>(hinted_baseline<HertzLaw>, kHertzSpring, kHertzDashpot);
}

TEST(BatchForce, HintGivesTheSameResultsInEachInstructionSet)
{
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) GTEST_SKIP() << "no AVX2/FMA";
  expect_hint_keeps_results<LinearLaw>(hinted_avx2<LinearLaw>, kLinearSpring, kLinearDashpot);
  expect_hint_keeps_results<HertzLaw>(hinted_avx2<HertzLaw>, kHertzSpring, kHertzDashpot);
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512dq") ||
      !__builtin_cpu_supports("avx512vl") || !__builtin_cpu_supports("avx512bw") ||
      !__builtin_cpu_supports("avx512cd"))
    GTEST_SKIP() << "no AVX-512 (F, DQ, VL, BW, CD): the AVX2 variant alone was checked";
  expect_hint_keeps_results<LinearLaw>(hinted_avx512<LinearLaw>, kLinearSpring, kLinearDashpot);
  expect_hint_keeps_results<HertzLaw>(hinted_avx512<HertzLaw>, kHertzSpring, kHertzDashpot);
#else
  GTEST_SKIP() << "no AVX2 or AVX-512 variant with this compiler";
#endif
}
