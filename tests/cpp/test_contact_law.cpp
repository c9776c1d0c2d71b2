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
  const Vec3 vt = tangential_velocity(vi, {0, 0, 0}, w, w, kRadius, kRadius, n);
  EXPECT_NEAR(vt.x, 0.0, 1e-15);
  // normal relative velocity is removed (eq. 3)
  const Vec3 vt2 = tangential_velocity({1.0, 2.0, 3.0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, kRadius, kRadius, n);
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
