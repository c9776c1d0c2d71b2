// Unit tests of the engine-neutral Hertz-Mindlin law of contact_law.h
// (hertz_contact_step and its pieces), against closed-form Hertz results.
#include "contact_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace granwave;

namespace {
const double kRadius = 1e-3;                                                  // m
const double kMass = 2000.0 * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius;    // kg
const double kKn = 2e8;                                                       // N/m^2
const double kEpsilon = std::numeric_limits<double>::epsilon();

HertzParams hertz(double kn, double alpha)
{
  HertzParams p = {kn, 1.0, 0.0, 0.0, 0.0, 0.0};
  p.alpha = alpha;    // set directly: alpha = 0 is the undamped law
  return p;
}

// Head-on collision of two equal spheres (masses kMass, radii kRadius) by
// velocity Verlet as LAMMPS' fix nve: half kick, drift, force, half kick.
// Starts at a gap of `gap` with approach speed v; returns the largest overlap
// over the steps, the number of steps in contact and the separation speed.
struct Collision {
  double max_overlap;
  int contact_steps;
  double exit_speed;
};
Collision collide(const HertzParams &p, double v, double dt, double gap)
{
  double x1 = 0.0, x2 = 2 * kRadius + gap, v1 = 0.5 * v, v2 = -0.5 * v;
  const double reff = effective_radius(kRadius, kRadius), mij = 0.5 * kMass;
  auto force = [&](double &f1) {
    f1 = 0.0;
    const double r = x2 - x1;
    if (r >= 2 * kRadius) return 0.0;
    const ContactInput in = {{x1 - x2, 0, 0}, r * r, 2 * kRadius, {v1 - v2, 0, 0}, {0, 0, 0}};
    const HertzContactStep s = hertz_contact_step<FRICTIONLESS>(p, in, reff, mij, {{0, 0, 0}, 0}, dt);
    f1 = s.step.force.x;
    return s.step.k.overlap;
  };
  double f1 = 0.0;
  force(f1);
  Collision out = {0.0, 0, 0.0};
  bool touched = false;
  for (int step = 0; step < 10000000; step++) {
    v1 += 0.5 * dt * f1 / kMass;
    v2 -= 0.5 * dt * f1 / kMass;
    x1 += dt * v1;
    x2 += dt * v2;
    const double overlap = force(f1);
    v1 += 0.5 * dt * f1 / kMass;
    v2 -= 0.5 * dt * f1 / kMass;
    if (overlap > 0.0) {
      touched = true;
      out.contact_steps++;
      out.max_overlap = std::fmax(out.max_overlap, overlap);
    } else if (touched) {
      break;
    }
  }
  out.exit_speed = v2 - v1;
  return out;
}
}    // namespace

// The contact time constant: t_c = 2 (delta_max/v) int_0^1 (1 - u^(5/2))^(-1/2) du
// (energy (1/2) m v'^2 + (2/5) k sqrt(R) delta^(5/2) conserved), and the integral
// is (2/5) B(2/5, 1/2) = (2/5) Gamma(2/5) Gamma(1/2) / Gamma(9/10) = 2.943275...:
// the quoted 2.9432 is its first 5 digits truncated (rounded it would be 2.9433).
double contact_time_constant() { return 2.0 * 0.4 * std::tgamma(0.4) * std::sqrt(M_PI) / std::tgamma(0.9); }
TEST(HertzCollision, ContactTimeConstant)
{
  const double c = contact_time_constant();
  EXPECT_GE(c, 2.9432);
  EXPECT_LT(c, 2.9433);
}

// Undamped collision against delta_max = (5 m_ij v^2 / (4 kn sqrt(R_ij)))^(2/5) and
// t_c = 2.9432 delta_max / v.  Error bounds, from the integrator:
// - the overlap is sampled at steps: within dt/2 of the peak, below it by at most
//   (1/2) (F_max/m_ij) (dt/2)^2;  velocity Verlet's orbit of an oscillator of
//   frequency omega has an amplitude off by omega^2 dt^2/8 relative, omega^2 at most
//   omega_max^2 = (3/2) kn a_max / m_ij (the tangent stiffness at the peak);
// - the contact is counted in whole steps (+- dt), and Verlet's period is off by
//   omega^2 dt^2/24 relative, omega <= omega_max.
// (Entry and exit between steps cost impulses of F(v dt) dt = O(dt^(5/2)), negligible.)
TEST(HertzCollision, UndampedOverlapAndDurationWithinVerletBounds)
{
  // e = 1 is the undamped law (the style's coefficients, hertz_prepared)
  const HertzParams p = hertz_prepared({kKn, 1.0, 0.0, 0.0, 0.0, 0.0});
  const double v = 0.1, mij = 0.5 * kMass, reff = 0.5 * kRadius;
  const double delta_max = std::pow(5.0 * mij * v * v / (4.0 * kKn * std::sqrt(reff)), 0.4);
  const double tc = contact_time_constant() * delta_max / v;
  const double a_max = contact_radius(reff, delta_max);
  const double w2 = hertz_tangent_stiffness(kKn, a_max) / mij;
  const double f_max = hertz_elastic_force(kKn, a_max, delta_max);
  for (double steps : {100.0, 400.0}) {
    const double dt = tc / steps;
    const Collision c = collide(p, v, dt, 0.37 * v * dt);
    const double overlap_bound = f_max / mij * dt * dt / 8.0 + delta_max * w2 * dt * dt / 8.0;
    EXPECT_NEAR(c.max_overlap, delta_max, overlap_bound) << "dt = tc/" << steps;
    const double time_bound = dt + tc * w2 * dt * dt / 24.0;
    EXPECT_NEAR(c.contact_steps * dt, tc, time_bound) << "dt = tc/" << steps;
    // elastic: the separation speed is the approach speed, to the O(dt^2) energy error
    EXPECT_NEAR(c.exit_speed, v, v * w2 * dt * dt / 8.0);
  }
}

// Tsuji's damping makes the restitution independent of the impact speed: with
// x = delta/delta_0, t/t_0, delta_0 = (m_ij v^2/(kn sqrt(R)))^(2/5), t_0 = delta_0/v,
// m_ij delta'' = -kn sqrt(R) delta^(3/2) - alpha sqrt(m_ij kn sqrt(R)) delta^(1/4) delta'
// becomes x'' = -x^(3/2) - alpha x^(1/4) x', free of v.  Velocity Verlet with the
// step dt = h t_0 and the same entry phase (gap = g v dt) is the same discrete map in
// these units, so the two restitutions differ only by round-off: N steps of a few
// operations each with relative error eps, summed: 16 N eps is generous.
TEST(HertzCollision, TsujiRestitutionIndependentOfImpactSpeed)
{
  const HertzParams p = hertz_prepared({kKn, 0.8, 0.0, 0.0, 0.0, 0.0});
  const double mij = 0.5 * kMass, reff = 0.5 * kRadius;
  double e[2], e_half = 0.0;
  int steps[2];
  const double speeds[2] = {0.05, 0.5};
  for (int k = 0; k < 2; k++) {
    const double v = speeds[k];
    const double t0 = std::pow(mij * v * v / (kKn * std::sqrt(reff)), 0.4) / v;
    const double dt = t0 / 300.0;
    const Collision c = collide(p, v, dt, 0.37 * v * dt);
    e[k] = c.exit_speed / v;
    steps[k] = c.contact_steps;
    if (k == 0) e_half = collide(p, v, 0.5 * dt, 0.37 * v * 0.5 * dt).exit_speed / v;
  }
  EXPECT_EQ(steps[0], steps[1]);
  EXPECT_NEAR(e[0], e[1], 16.0 * steps[0] * kEpsilon);
  // and it is the e it was set for: Verlet's error e(dt) - e is c dt^p, p >= 1, so
  // |e(dt) - e| <= |e(dt) - e(dt/2)| / (1 - 2^-p) <= 2 |e(dt) - e(dt/2)|; plus the
  // 1e-11 of tsuji_restitution.  (LAMMPS' polynomial alpha gives 0.853 here.)
  EXPECT_NEAR(e[0], 0.8, 2.0 * std::fabs(e[0] - e_half) + 1e-10);
  printf("Tsuji alpha(0.8) = %.9f: restitution %.9f at v = 0.05 and %.9f at 0.5 m/s (dt/2: %.9f)\n", p.alpha, e[0],
         e[1], e_half);
}

// F_el = dE/d(delta) with E = (2/5) kn a delta^2, and dF_el/d(delta) = (3/2) kn a:
// central differences with step h, truncation h^2/6 |f'''| (f''' of E is F'' =
// (3/4) kn sqrt(R) delta^(-1/2), of F it is F''' = -(3/8) kn sqrt(R) delta^(-3/2)),
// and the round-off 2 eps |f| / h of the difference quotient.
TEST(HertzLaw, EnergyAndTangentStiffnessAreDerivatives)
{
  const double reff = 0.5e-3, delta = 3e-6, h = 1e-9;
  auto energy = [&](double d) { return hertz_normal_energy(kKn, contact_radius(reff, d), d); };
  auto force = [&](double d) { return hertz_elastic_force(kKn, contact_radius(reff, d), d); };
  const double fd_force = (energy(delta + h) - energy(delta - h)) / (2 * h);
  const double bound_force = h * h / 6 * 0.75 * kKn * std::sqrt(reff / delta) + 2 * kEpsilon * energy(delta) / h;
  EXPECT_NEAR(fd_force, force(delta), bound_force);
  const double fd_stiff = (force(delta + h) - force(delta - h)) / (2 * h);
  const double bound_stiff = h * h / 6 * 0.375 * kKn * std::sqrt(reff) * std::pow(delta, -1.5) +
      2 * kEpsilon * force(delta) / h;
  EXPECT_NEAR(fd_stiff, hertz_tangent_stiffness(kKn, contact_radius(reff, delta)), bound_stiff);
}

// alpha(e) inverts e(alpha): e = 1 is alpha = 0 exactly, undamped e(0) = 1 by
// energy conservation (to the integrator's 1e-11), and the inverse returns e to
// the root finder's 1e-12 (plus 1e-11) over the range the style takes.
TEST(HertzLaw, TsujiAlphaInvertsTheRestitution)
{
  EXPECT_EQ(tsuji_alpha(1.0), 0.0);
  EXPECT_NEAR(tsuji_restitution(0.0), 1.0, 1e-11);
  double previous = -1.0;
  for (double e : {TSUJI_MIN_RESTITUTION, 0.05, 0.2, 0.5, 0.8, 0.9, 0.99, 0.999}) {
    const double alpha = tsuji_alpha(e);
    EXPECT_NEAR(tsuji_restitution(alpha), e, 2e-11) << "e = " << e;
    if (previous >= 0.0) EXPECT_LT(alpha, previous) << "alpha falls as e grows";
    previous = alpha;
  }
}

// Small damping, first order: e = 1 - dE with dE = alpha int x^(1/4) x'^2 ds over
// the undamped orbit (x'^2 = 1 - (4/5) x^(5/2)) = 2 alpha int_0^xm x^(1/4)
// sqrt(1 - (4/5) x^(5/2)) dx = 2 alpha (2/5) sqrt(5/4) B(1/2, 3/2) = alpha pi sqrt(5)/5.
// At alpha = 1e-5 the O(alpha^2) rest is 1e-5 relative for a coefficient of 1 (1e-3
// allows 100), the integrator's 1e-11 is 1e-6 relative.  A factor in eta (e.g.
// m_ij against the sphere mass, sqrt(2)) would be 41 % off.
TEST(HertzLaw, TsujiRestitutionSmallDampingSlope)
{
  const double alpha = 1e-5;
  const double slope = (1.0 - tsuji_restitution(alpha)) / alpha;
  EXPECT_NEAR(slope, M_PI * std::sqrt(5.0) / 5.0, 1e-3 * M_PI * std::sqrt(5.0) / 5.0);
}

// Mindlin unloading (LAMMPS' mindlin, not mindlin_rescale): a stuck contact
// whose overlap shrinks keeps its spring xi, and its force is k_t a_new xi.
TEST(HertzLaw, SpringKeptWhenContactRadiusShrinks)
{
  HertzParams p = hertz_prepared({kKn, 0.9, 1e8, 0.0, 0.5, 0.5});
  const double reff = 0.5e-3, mij = 0.5 * kMass;
  const TangentialState stored = {{0.0, 2e-8, 0.0}, 0.0};
  for (double delta : {4e-6, 1e-6}) {
    const double r = 2 * kRadius - delta;
    const ContactInput in = {{r, 0, 0}, r * r, 2 * kRadius, {0, 0, 0}, {0, 0, 0}};
    const HertzContactStep s = hertz_contact_step<SPRING_FRICTION>(p, in, reff, mij, stored, 1e-7);
    const double a = contact_radius(reff, s.step.k.overlap);    // the overlap as the law rounds it
    EXPECT_EQ(s.step.next.sliding, 0.0) << "sticks";
    EXPECT_DOUBLE_EQ(s.step.next.spring.y, 2e-8);    // kept (no velocity: no increment)
    EXPECT_NEAR(s.step.ft.y, -1e8 * a * 2e-8, 4 * kEpsilon * 1e8 * a * 2e-8);    // a few roundings
    EXPECT_DOUBLE_EQ(s.kt_a, 1e8 * a);
  }
}
