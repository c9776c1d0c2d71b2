/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   Contact law of Mouraille & Luding, J. Stat. Mech. (2006) P07023, eqs. 1-8.
   Engine-neutral: no LAMMPS or LIGGGHTS headers, testable on its own.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_CONTACT_LAW_H
#define GRANWAVE_CONTACT_LAW_H

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

// The law's functions are inlined into the engines' force loops whatever the
// optimisation level: LIGGGHTS builds with -O2, at which GCC kept them as
// calls that pass the contact's state through the stack (measured: 50 ns per
// contact in the law, 3.5x LIGGGHTS' own tangential history model).
#if defined(__GNUC__)
#define GRANWAVE_INLINE inline __attribute__((always_inline))
#else
#define GRANWAVE_INLINE inline
#endif

namespace granwave {

struct Vec3 {
  double x, y, z;
};

GRANWAVE_INLINE Vec3 operator+(const Vec3 &a, const Vec3 &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
GRANWAVE_INLINE Vec3 operator-(const Vec3 &a, const Vec3 &b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
GRANWAVE_INLINE Vec3 operator*(double s, const Vec3 &a) { return {s * a.x, s * a.y, s * a.z}; }
GRANWAVE_INLINE double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
GRANWAVE_INLINE Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
GRANWAVE_INLINE double norm2(const Vec3 &a) { return dot(a, a); }

// Coefficients of one type pair (SI units in the paper's scene).
struct ContactParams {
  double kn;        // normal stiffness k (force/length)
  double gamman;    // normal damping gamma0 (mass/time, absolute)
  double kt;        // tangential stiffness (force/length)
  double gammat;    // tangential damping (mass/time, absolute)
  double mus;       // static friction coefficient
  double mud;       // dynamic friction coefficient, mud <= mus
};

// The law's coefficients, one entry each: the pair_coeff keyword (also the
// positional order, the write_data columns and the order of restart files),
// its unit and what a keyword pair_coeff takes when it is not given.  Every
// coefficient is a finite number >= 0, and a type pair without pair_coeff
// takes the geometric mean of its two types' values.  Parsing, mixing,
// write_data and restart files go through this table for every coefficient
// (the law's keyword for both frictions, both_frictions, is the one
// addition of the parser).  Params is the coefficient struct of the law
// (ContactParams, HertzParams).
template <class Params> struct CoefficientOf {
  const char *name;
  const char *unit;
  double Params::*field;
  bool required;        // keyword form: must be given
  int default_from;     // keyword form, not given: the value of coefficient [default_from] (-1: 0)
};

template <class Params> struct LawDescriptorOf {
  const char *name;              // named in restart files, checked on read
  const CoefficientOf<Params> *coefficients;
  int count;
  const char *both_frictions;    // keyword that sets mus and mud at once
};
using Coefficient = CoefficientOf<ContactParams>;
using LawDescriptor = LawDescriptorOf<ContactParams>;

inline constexpr Coefficient MOURAILLE_LUDING_COEFFICIENTS[] = {
    {"kn", "N/m", &ContactParams::kn, true, -1},           // eq. 1, k
    {"gamman", "kg/s", &ContactParams::gamman, false, -1},  // eq. 1, gamma0
    {"kt", "N/m", &ContactParams::kt, false, -1},          // eq. 5
    {"gammat", "kg/s", &ContactParams::gammat, false, -1},  // eq. 5
    {"mus", "1", &ContactParams::mus, false, -1},           // static Coulomb limit
    {"mud", "1", &ContactParams::mud, false, 4},            // dynamic limit, defaults to mus ([4])
};
// every field of ContactParams is in the table: a field added without its entry would be
// left out of mixing, restart files and write_data
static_assert(sizeof(ContactParams) == sizeof(MOURAILLE_LUDING_COEFFICIENTS) / sizeof(Coefficient) * sizeof(double),
              "one table entry per coefficient");
inline constexpr LawDescriptor MOURAILLE_LUDING_LAW = {
    "mouraille-luding-2006", MOURAILLE_LUDING_COEFFICIENTS,
    int(sizeof(MOURAILLE_LUDING_COEFFICIENTS) / sizeof(Coefficient)), "mu"};

// What the coefficients of one pair must satisfy together besides each being
// >= 0: the paper's mu_d <= mu_s (section 2.1).
inline bool coefficients_consistent(const ContactParams &p) { return p.mud <= p.mus; }
// a number as a message names it
inline std::string coefficient_text(double v)
{
  char buf[32];
  snprintf(buf, sizeof(buf), "%.15g", v);
  return buf;
}
// what the coefficients of one pair violate together, "" if nothing (the parser's message)
inline std::string coefficients_problem(const ContactParams &p)
{
  if (coefficients_consistent(p)) return "";
  return "mud = " + coefficient_text(p.mud) + " must not exceed mus = " + coefficient_text(p.mus);
}

// Geometric mean of two types' coefficients, entry by entry (other members: a's).
template <class Params>
inline Params mixed(const LawDescriptorOf<Params> &law, const Params &a, const Params &b)
{
  Params m = a;
  for (int c = 0; c < law.count; c++) {
    auto field = law.coefficients[c].field;
    m.*field = std::sqrt(a.*field * b.*field);
  }
  return m;
}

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
GRANWAVE_INLINE double normal_force(const ContactParams &p, double overlap, double overlap_rate)
{
  return p.kn * overlap + p.gamman * overlap_rate;
}

// Eq. 2 for a small tilt s^2 <= 1e-6 |xi|^2 (s = n.xi): the length factor
// sqrt(|xi|^2/|proj|^2) = (1 - c)^(-1/2) = 1 + c/2 + 3c^2/8 + O(c^3), c = s^2/|xi|^2;
// the neglected 5c^3/16 < 1e-18 is below double precision (no sqrt, no division
// by |proj|).  |xi| = 0 gives 1.
GRANWAVE_INLINE double small_tilt_scale(double s2, double len2)
{
  const double c = s2 * (1.0 / (len2 > 0.0 ? len2 : 1.0));    // 1/len2 does not wait for n
  return 1.0 + c * (0.5 + 0.375 * c);
}
GRANWAVE_INLINE bool small_tilt(double s2, double len2) { return s2 <= 1e-6 * len2; }

// Eq. 2: rotate the old spring into the plane normal to n keeping its length;
// zero when its projection vanishes.
GRANWAVE_INLINE Vec3 rotate_spring(const Vec3 &spring, const Vec3 &n)
{
  const double len2 = norm2(spring);
  const double s = dot(n, spring);
  const Vec3 proj = spring - s * n;
  const double s2 = s * s;
  if (small_tilt(s2, len2)) return small_tilt_scale(s2, len2) * proj;
  const double proj2 = norm2(proj);
  if (proj2 <= 1e-24 * len2) return {0.0, 0.0, 0.0};
  return std::sqrt(len2 / proj2) * proj;
}

// Eqs. 3-4: tangential part of the relative surface velocity at the contact,
// from v_i - v_j, its normal part vn = n.(v_i - v_j) and w = a_i omega_i + a_j omega_j
// (n x w is already tangential).  n points from j to i.
GRANWAVE_INLINE Vec3 surface_tangential_velocity(const Vec3 &vrel, double vn, const Vec3 &n, const Vec3 &w)
{
  return (vrel - vn * n) + cross(n, w);
}

// Eq. 5: tangential test force of the spring and the dashpot.
GRANWAVE_INLINE Vec3 test_force(const ContactParams &p, const Vec3 &spring, const Vec3 &vt)
{
  return -1.0 * (p.kt * spring + p.gammat * vt);
}

// The Coulomb limit of a state: mus |f_n| when static (1), mud |f_n| when
// sliding (2): sliding lasts while |f_o| > mud |f_n|, after which the static
// limit applies again (stick-slip).  The limits use |f_n|.
template <class Params>
GRANWAVE_INLINE double coulomb_limit(const Params &p, double sliding, double normal_force_abs)
{
  return (sliding != 0.0 ? p.mud : p.mus) * normal_force_abs;
}

// Eqs. 7, 8, the sliding case: f_t = mud |f_n| t with t = f_o/|f_o|, and the
// spring that gives back exactly that force in eq. 5 (none when kt = 0).
GRANWAVE_INLINE void slide(const ContactParams &p, const Vec3 &test, double test2, const Vec3 &vt,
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
GRANWAVE_INLINE TangentialResult tangential_force(const ContactParams &p, const TangentialState &now,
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
GRANWAVE_INLINE TangentialResult tangential_force_half_step(const ContactParams &p,
                                                   const TangentialState &stored, const Vec3 &vt,
                                                   double normal_force_abs, double dt)
{
  return tangential_force(p, {stored.spring + dt * vt, stored.sliding}, vt, normal_force_abs);
}

// What the tangential law of a contact keeps, chosen from its coefficients:
// no friction (eq. 1 only), a dashpot (kt = 0: the stick/slip state) or the
// spring (eqs. 1-8: spring xi and state).
enum Model : int { FRICTIONLESS = 0, DASHPOT_FRICTION = 1, SPRING_FRICTION = 2 };

// The history of one contact in the engine's per-contact slots (LAMMPS fix
// neigh/history, LIGGGHTS contact history): xi in slots 0..2 with a spring,
// the stick/slip state in the last slot.
constexpr int history_size(int model) { return model == SPRING_FRICTION ? 4 : model == DASHPOT_FRICTION ? 1 : 0; }
template <int MODEL> GRANWAVE_INLINE TangentialState load_history(const double *h)
{
  if (MODEL == SPRING_FRICTION) return {{h[0], h[1], h[2]}, h[3]};
  if (MODEL == DASHPOT_FRICTION) return {{0.0, 0.0, 0.0}, h[0]};
  return {{0.0, 0.0, 0.0}, 0.0};
}
template <int MODEL> GRANWAVE_INLINE void store_history(double *h, const TangentialState &s)
{
  if (MODEL == SPRING_FRICTION) {
    h[0] = s.spring.x;
    h[1] = s.spring.y;
    h[2] = s.spring.z;
  }
  if (MODEL != FRICTIONLESS) h[history_size(MODEL) - 1] = s.sliding;
}
// The same as a record of a ContactBatch (spring x, y, z, state), copied whole.
template <int MODEL> GRANWAVE_INLINE void load_history(const double *h, double *record)
{
  static_assert(MODEL != SPRING_FRICTION || history_size(MODEL) == 4, "record = history");
  if (MODEL == SPRING_FRICTION) std::memcpy(record, h, 4 * sizeof(double));
  if (MODEL == DASHPOT_FRICTION) {    // no spring
    record[0] = record[1] = record[2] = 0.0;
    record[3] = h[0];
  }
}
template <int MODEL> GRANWAVE_INLINE void store_history(double *h, const double *record)
{
  if (MODEL == SPRING_FRICTION) std::memcpy(h, record, 4 * sizeof(double));
  if (MODEL == DASHPOT_FRICTION) h[0] = record[3];
}
// The same contact seen from the partner (j, i): -xi, the same state.
GRANWAVE_INLINE void partner_history(const double *h, double *partner, int size)
{
  for (int m = 0; m < size - 1; m++) partner[m] = -h[m];
  if (size > 0) partner[size - 1] = h[size - 1];
}

// Eqs. 1, 3, 4 of one contact from the engine's data.
struct ContactInput {
  Vec3 branch;      // x_i - x_j
  double rsq;       // |x_i - x_j|^2, 0 < rsq < radsum^2
  double radsum;    // a_i + a_j
  Vec3 vrel;        // v_i - v_j
  Vec3 w;           // a_i omega_i + a_j omega_j (friction only)
};
// A value rounded as it stands: the compiler may not fuse it into a multiply-add.
GRANWAVE_INLINE Vec3 rounded(Vec3 a)
{
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  asm("" : "+x"(a.x), "+x"(a.y), "+x"(a.z));
#elif defined(__GNUC__)
  asm("" : "+m"(a));
#endif
  return a;
}
// w of ContactInput from a_i omega_i and a_j omega_j, both products rounded before
// the sum: every force loop (over pairs or atoms, batched or scalar, any instruction
// set) then rounds it alike, whichever product it computes once per atom.
GRANWAVE_INLINE Vec3 lever_sum(const Vec3 &ai_omega_i, double aj, const Vec3 &omega_j)
{
  return rounded(ai_omega_i) + rounded(aj * omega_j);
}
struct Kinematics {
  double nx, ny, nz, overlap, fn, vtx, vty, vtz;    // flat: the vectoriser splits it
  Vec3 n() const { return {nx, ny, nz}; }
  Vec3 vt() const { return {vtx, vty, vtz}; }
};
template <bool FRICTION> GRANWAVE_INLINE Kinematics kinematics(const ContactParams &p, const ContactInput &c)
{
  const double rsqinv = 1.0 / c.rsq;    // in parallel with the square root
  const double r = std::sqrt(c.rsq);
  const double rinv = r * rsqinv;
  const Vec3 n = rinv * c.branch;
  const double overlap = c.radsum - r;
  const double vn = dot(c.vrel, n);
  const double fn = normal_force(p, overlap, -vn);    // eq. 1
  const Vec3 vt = FRICTION ? surface_tangential_velocity(c.vrel, vn, n, c.w) : Vec3{0.0, 0.0, 0.0};
  return {n.x, n.y, n.z, overlap, fn, vt.x, vt.y, vt.z};
}

// One step of one contact: eqs. 1-8 with the half-step order of
// tangential_force_half_step(), from the stored history (spring not yet
// rotated).  force = f_n n + f_t acts on i (-force on j); the torques are
// t_i = -a_i n x f_t, t_j = -a_j n x f_t.  dt = 0: the force of the stored spring.
struct ContactStep {
  Kinematics k;
  Vec3 spring;             // the spring of eq. 5 at t (rotated, incremented)
  Vec3 ft;                 // eq. 8 (or 5), on i
  Vec3 nxf;                // n x f_t
  Vec3 force;              // f_n n + f_t on i
  TangentialState next;    // spring at t (eq. 7 when sliding) and state
};
// Eqs. 2-8 of one contact whose kinematics (n, f_n, v_t) are known: the
// tangential part of contact_step (an engine that computes eq. 1 itself, as
// LIGGGHTS' normal models do, starts here).  Sets spring, ft, nxf and next.
template <int MODEL>
GRANWAVE_INLINE void tangential_step(const ContactParams &p, const Kinematics &k, const TangentialState &stored, double dt,
                            ContactStep &out)
{
  if (MODEL == FRICTIONLESS) {
    out.spring = out.ft = out.nxf = {0.0, 0.0, 0.0};
    out.next = {{0.0, 0.0, 0.0}, 0.0};
    return;
  }
  const Vec3 n = k.n();
  out.spring = MODEL == SPRING_FRICTION ? rotate_spring(stored.spring, n) : Vec3{0.0, 0.0, 0.0};    // eq. 2
  const TangentialResult t = tangential_force_half_step(p, {out.spring, stored.sliding}, k.vt(), std::fabs(k.fn),
                                                        MODEL == SPRING_FRICTION ? dt : 0.0);
  if (MODEL == SPRING_FRICTION) out.spring = out.spring + dt * k.vt();    // eq. 6
  out.ft = t.force;
  out.next = t.next;
  out.nxf = cross(n, t.force);
}

template <int MODEL>
GRANWAVE_INLINE ContactStep contact_step(const ContactParams &p, const ContactInput &c, const TangentialState &stored,
                                double dt)
{
  ContactStep out;
  out.k = kinematics<MODEL != FRICTIONLESS>(p, c);
  tangential_step<MODEL>(p, out.k, stored, dt, out);
  out.force = out.k.fn * out.k.n() + out.ft;
  return out;
}

/* ----------------------------------------------------------------------
   Hertz-Mindlin normal law with Tsuji damping, and the tangential law of
   eqs. 2-8 with the Mindlin stiffness k_t a: as LAMMPS' pair_style granular
   "hertz k_n e damping tsuji tangential mindlin k_t x_gammat mu"
   (LAMMPS src/GRANULAR/gran_sub_mod_normal.cpp, gran_sub_mod_damping.cpp,
   gran_sub_mod_tangential.cpp), with eqs. 5-8's static and dynamic limits.
------------------------------------------------------------------------- */

// Coefficients of one type pair of the Hertz law.
struct HertzParams {
  double kn;             // k_n (force/area): F_el = k_n a delta
  double restitution;    // e of Tsuji's damping, 0 <= e <= 1
  double kt;             // k_t (force/area): Mindlin tangential stiffness k_t a
  double xgammat;        // tangential damping / normal damping prefactor (dimensionless)
  double mus;            // static friction coefficient
  double mud;            // dynamic friction coefficient, mud <= mus
  double alpha = 0.0;    // Tsuji's alpha(e): derived, not a coefficient (hertz_prepared)
  double alpha_for = NAN;    // the e that alpha belongs to (NaN: none yet)
};

inline constexpr CoefficientOf<HertzParams> HERTZ_MINDLIN_COEFFICIENTS[] = {
    {"kn", "N/m^2", &HertzParams::kn, true, -1},              // F_el = kn a delta
    {"e", "1", &HertzParams::restitution, true, -1},          // Tsuji damping, restitution
    {"kt", "N/m^2", &HertzParams::kt, false, -1},             // Mindlin kt a (eq. 5)
    {"xgammat", "1", &HertzParams::xgammat, false, -1},       // eq. 5's gammat / normal prefactor
    {"mus", "1", &HertzParams::mus, false, -1},
    {"mud", "1", &HertzParams::mud, false, 4},                // defaults to mus
};
inline constexpr LawDescriptorOf<HertzParams> HERTZ_MINDLIN_LAW = {
    "hertz-mindlin-tsuji", HERTZ_MINDLIN_COEFFICIENTS,
    int(sizeof(HERTZ_MINDLIN_COEFFICIENTS) / sizeof(CoefficientOf<HertzParams>)), "mu"};


// Tsuji et al., Powder Technol. 71 (1992) 239: with eta = alpha sqrt(m_ij k_n a)
// a collision is x'' = -x^(3/2) - alpha x^(1/4) x' in x = delta/delta_0,
// delta_0 = (m_ij v^2/(k_n sqrt(R_ij)))^(2/5), time in units of delta_0/v, for
// every impact speed v: x(0) = 0, x'(0) = 1 and the restitution is e = -x' when x
// returns to 0.  tsuji_restitution(alpha) integrates it (RK4, steps of 1 % of x
// near both ends, 1e-3 between; start and end from the series of x near 0):
// its error is about 1e-11 (against a Dormand-Prince solution at tolerance 1e-12).
// e falls to 0 at alpha ~ 2.05, past which the spheres never separate.
GRANWAVE_INLINE void tsuji_rhs(double alpha, double x, double v, double &dx, double &dv)
{
  const double xp = x > 0.0 ? x : 0.0;
  dx = v;
  dv = -xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v;
}
inline double tsuji_restitution(double alpha)
{
  const double s0 = 1e-6;    // x = s - alpha (16/45) s^(9/4) - (4/35) s^(7/2) + ... near s = 0
  double x = s0 - alpha * (16.0 / 45.0) * std::pow(s0, 2.25) - (4.0 / 35.0) * std::pow(s0, 3.5);
  double v = 1.0 - alpha * 0.8 * std::pow(s0, 1.25) - 0.4 * std::pow(s0, 2.5);
  const double x_end = 1e-8, fraction = 0.01, h_max = 1e-3;
  for (int n = 0; n < 2000000; n++) {
    if (v < 0.0 && x <= x_end) {
      // the last x: dv = (-x^(3/2)/v - alpha x^(1/4)) dx from x to 0
      const double xe = x > 0.0 ? x : 0.0;
      return -(v + xe * xe * std::sqrt(xe) / (2.5 * v) + alpha * 0.8 * std::pow(xe, 1.25));
    }
    double h = fraction * x < h_max ? fraction * x : h_max;
    if (v < 0.0 && x + v * h < x_end) h = (x - x_end) / -v;
    if (h < 1e-12) h = 1e-12;
    double k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    tsuji_rhs(alpha, x, v, k1x, k1v);
    tsuji_rhs(alpha, x + 0.5 * h * k1x, v + 0.5 * h * k1v, k2x, k2v);
    tsuji_rhs(alpha, x + 0.5 * h * k2x, v + 0.5 * h * k2v, k3x, k3v);
    tsuji_rhs(alpha, x + h * k3x, v + h * k3v, k4x, k4v);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return 0.0;    // still creeping apart: e is 0 to the precision asked for
}
// The smallest restitution the style takes: below it alpha is within 1 % of the
// separating limit and the integration creeps (e = 0.01: alpha = 1.86).
inline constexpr double TSUJI_MIN_RESTITUTION = 0.01;
// alpha(e), the inverse of tsuji_restitution (decreasing in alpha), for
// TSUJI_MIN_RESTITUTION <= e <= 1, to |e(alpha) - e| < 1e-12 (Illinois regula falsi
// on [0, 2.1]); e = 1 gives alpha = 0 exactly.
inline double tsuji_alpha(double e)
{
  if (e >= 1.0) return 0.0;
  double lo = 0.0, hi = 2.1;
  double flo = 1.0 - e, fhi = -e;    // f = e(alpha) - e: 1 - e at alpha = 0, -e past the separating limit
  int side = 0;
  for (int it = 0; it < 200; it++) {
    const double mid = (lo * fhi - hi * flo) / (fhi - flo);
    const double fm = tsuji_restitution(mid) - e;
    if (std::fabs(fm) < 1e-12 || hi - lo < 1e-15) return mid;
    if ((fm > 0.0) == (flo > 0.0)) {
      lo = mid;
      flo = fm;
      if (side == -1) fhi *= 0.5;
      side = -1;
    } else {
      hi = mid;
      fhi = fm;
      if (side == 1) flo *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (lo + hi);
}
// LAMMPS' tsuji damping (gran_sub_mod_damping.cpp) takes alpha from a polynomial
// fit of e; with m_ij in eta it gives other restitutions (0.853 for e = 0.8), about
// sqrt(2) too little alpha.  For tests against pair_style granular: the e that
// polynomial needs for a given alpha is found there.
inline double lammps_tsuji_polynomial(double e)
{
  const double e2 = e * e, e3 = e2 * e;
  return 1.2728 - 4.2783 * e + 11.087 * e2 - 22.348 * e3 + 27.467 * e2 * e2 - 18.022 * e2 * e3 +
      4.8218 * e3 * e3;
}
// mu_d <= mu_s (section 2.1) and TSUJI_MIN_RESTITUTION <= e <= 1.
inline bool coefficients_consistent(const HertzParams &p)
{
  return p.mud <= p.mus && p.restitution >= TSUJI_MIN_RESTITUTION && p.restitution <= 1.0;
}
inline std::string coefficients_problem(const HertzParams &p)
{
  if (p.mud > p.mus) return "mud = " + coefficient_text(p.mud) + " must not exceed mus = " + coefficient_text(p.mus);
  if (coefficients_consistent(p)) return "";
  const std::string low = coefficient_text(TSUJI_MIN_RESTITUTION);
  return "e = " + coefficient_text(p.restitution) + " must be in [" + low + ", 1] (below " + low +
      ", Tsuji's spheres hardly separate)";
}
// The derived alpha of a coefficient set, computed again only when e changed.
inline HertzParams hertz_prepared(HertzParams p)
{
  if (!(p.alpha_for == p.restitution)) {
    p.alpha = tsuji_alpha(p.restitution);
    p.alpha_for = p.restitution;
  }
  return p;
}

// R_ij = a_i a_j / (a_i + a_j)
GRANWAVE_INLINE double effective_radius(double ai, double aj) { return ai * aj / (ai + aj); }
// contact radius a = sqrt(R_ij delta)
GRANWAVE_INLINE double contact_radius(double reff, double overlap) { return std::sqrt(reff * overlap); }
// elastic normal force F_el = k_n a delta = k_n sqrt(R_ij) delta^(3/2)
GRANWAVE_INLINE double hertz_elastic_force(double kn, double a, double overlap) { return kn * a * overlap; }
// tangent stiffness dF_el/d(delta) = (3/2) k_n a (stability estimates)
GRANWAVE_INLINE double hertz_tangent_stiffness(double kn, double a) { return 1.5 * kn * a; }
// elastic energy int_0^delta F_el = (2/5) k_n sqrt(R_ij) delta^(5/2) = (2/5) k_n a delta^2
GRANWAVE_INLINE double hertz_normal_energy(double kn, double a, double overlap) { return 0.4 * kn * a * overlap * overlap; }
// Tsuji's damping prefactor eta = alpha sqrt(m_ij F_el/delta) = alpha sqrt(m_ij k_n a),
// i.e. alpha sqrt(m_ij k_n sqrt(R_ij)) delta^(1/4); F_n = F_el + eta d(delta)/dt
// (written with k_n a: no division by delta)
GRANWAVE_INLINE double tsuji_prefactor(double alpha, double reduced_mass, double kn, double a)
{
  return alpha * std::sqrt(reduced_mass * kn * a);
}
// The tangential law of eqs. 2-8 at this contact: stiffness k_t a (Mindlin) and
// dashpot x_gammat eta (LAMMPS' mindlin: the tangential damping is the normal
// prefactor times x_gammat).  The spring xi is kept as it is when a changes
// (LAMMPS' mindlin, not mindlin_rescale): the force k_t a xi follows a.
GRANWAVE_INLINE ContactParams mindlin_tangential(const HertzParams &p, double a, double eta)
{
  return {0.0, 0.0, p.kt * a, p.xgammat * eta, p.mus, p.mud};
}

// Hertz eq. 1 counterpart and eqs. 3-4: the kinematics of one contact with the
// reduced mass m_ij and R_ij; also the contact radius and the damping prefactor.
struct HertzKinematics {
  Kinematics k;    // fn = F_el + eta d(delta)/dt
  double a;        // contact radius
  double eta;      // Tsuji prefactor
};
template <bool FRICTION, bool DAMPED = true>
GRANWAVE_INLINE HertzKinematics hertz_kinematics(const HertzParams &p, const ContactInput &c, double reff,
                                                 double reduced_mass)
{
  const double rsqinv = 1.0 / c.rsq;    // in parallel with the square root (as kinematics())
  const double r = std::sqrt(c.rsq);
  const double rinv = r * rsqinv;
  const Vec3 n = rinv * c.branch;
  const double overlap = c.radsum - r;
  const double vn = dot(c.vrel, n);
  const double a = contact_radius(reff, overlap);
  const double elastic = hertz_elastic_force(p.kn, a, overlap);
  // DAMPED false (alpha = 0, e = 1): eta = 0 exactly, without its square root
  const double eta = DAMPED ? tsuji_prefactor(p.alpha, reduced_mass, p.kn, a) : 0.0;
  const double fn = elastic + eta * (-vn);
  const Vec3 vt = FRICTION ? surface_tangential_velocity(c.vrel, vn, n, c.w) : Vec3{0.0, 0.0, 0.0};
  return {{n.x, n.y, n.z, overlap, fn, vt.x, vt.y, vt.z}, a, eta};
}

// One step of one Hertz contact: the normal law above, then the same
// tangential_step as the linear law with the contact's ContactParams
// mindlin_tangential().  step.force acts on i; a and kt a for the energy.
struct HertzContactStep {
  ContactStep step;
  double a;       // contact radius
  double kt_a;    // tangential stiffness k_t a of this step
};
template <int MODEL>
GRANWAVE_INLINE HertzContactStep hertz_contact_step(const HertzParams &p, const ContactInput &c, double reff,
                                                    double reduced_mass, const TangentialState &stored, double dt)
{
  HertzContactStep out;
  const HertzKinematics hk = hertz_kinematics<MODEL != FRICTIONLESS>(p, c, reff, reduced_mass);
  out.step.k = hk.k;
  out.a = hk.a;
  const ContactParams t = mindlin_tangential(p, hk.a, hk.eta);
  out.kt_a = t.kt;
  tangential_step<MODEL>(t, hk.k, stored, dt, out.step);
  out.step.force = hk.k.fn * hk.k.n() + out.step.ft;
  return out;
}

// Elastic energy of a Hertz contact: (2/5) k_n a delta^2 + (1/2) k_t a |xi|^2.
GRANWAVE_INLINE double hertz_energy(const HertzParams &p, double a, double overlap, const Vec3 &spring)
{
  return hertz_normal_energy(p.kn, a, overlap) + 0.5 * p.kt * a * norm2(spring);
}

/* ----------------------------------------------------------------------
   The normal laws as the force loops see them (one loop, templated on the
   law): the coefficient struct and its descriptor, the derived values
   (prepared), the linear view the model choice and the friction warnings read
   (kn, gamman, kt, gammat, mus, mud), the law linearised at one contact
   (stability estimates), the terms of one contact (kinematics with the total
   normal force f_n, and the tangential stiffness and damping of eq. 5 at this
   contact), the whole contact step and the elastic energy.
   PAIR: R_ij and m_ij enter the law (the loops gather them per contact).
   A law is added here, to GRANWAVE_LAWS, and as a pair style of
   PairGranwaveLaw<its policy> (pair_granwave_law.h).
------------------------------------------------------------------------- */

struct ContactTerms {
  Kinematics k;
  double kt, gammat;    // eq. 5's stiffness and damping at this contact
  double a;             // contact radius (laws with PAIR; 0 otherwise)
};

// Eqs. 1-8: constant kn, gamman, kt, gammat.
struct LinearLaw {
  using Params = ContactParams;
  static constexpr bool PAIR = false;
  static const LawDescriptorOf<Params> &descriptor() { return MOURAILLE_LUDING_LAW; }
  static Params prepared(const Params &p) { return p; }
  static ContactParams linear_view(const Params &p) { return p; }
  static ContactParams linearised(const Params &p, double, double, double) { return p; }
  // damping costs a product here: one batched path serves every gamman
  static constexpr bool UNDAMPED_PATH = false;
  template <bool FRICTION, bool DAMPED = true>
  static GRANWAVE_INLINE ContactTerms terms(const Params &p, const ContactInput &c, double, double)
  {
    return {kinematics<FRICTION>(p, c), p.kt, p.gammat, 0.0};
  }
  template <int MODEL>
  static GRANWAVE_INLINE ContactStep step(const Params &p, const ContactInput &c, double, double,
                                          const TangentialState &stored, double dt)
  {
    return contact_step<MODEL>(p, c, stored, dt);
  }
  // (1/2) kn delta^2 + (1/2) kt |xi|^2
  static GRANWAVE_INLINE double energy(const Params &p, double overlap, double, const Vec3 &spring)
  {
    return 0.5 * p.kn * overlap * overlap + 0.5 * p.kt * norm2(spring);
  }
  // the same from ContactTerms::a (unused here)
  static GRANWAVE_INLINE double energy_at(const Params &p, double overlap, double, const Vec3 &spring)
  {
    return energy(p, overlap, 0.0, spring);
  }
  // constant stiffnesses: nothing to follow during a run
  static GRANWAVE_INLINE double contact_rate_squared(const Params &, bool, double, double, double) { return 0.0; }
};

// Hertz-Mindlin with Tsuji damping: kt a and xgammat eta at this contact.
struct HertzLaw {
  using Params = HertzParams;
  static constexpr bool PAIR = true;
  static const LawDescriptorOf<Params> &descriptor() { return HERTZ_MINDLIN_LAW; }
  static Params prepared(const Params &p) { return hertz_prepared(p); }
  // xgammat in gammat's place: the model choice reads only whether it is > 0
  static ContactParams linear_view(const Params &p) { return {p.kn, 0.0, p.kt, p.xgammat, p.mus, p.mud}; }
  // tangent stiffnesses (3/2) kn a and kt a, dashpots eta and xgammat eta at this overlap
  static ContactParams linearised(const Params &p, double reff, double mij, double overlap)
  {
    const double a = contact_radius(reff, overlap);
    const double eta = tsuji_prefactor(p.alpha, mij, p.kn, a);
    return {hertz_tangent_stiffness(p.kn, a), eta, p.kt * a, p.xgammat * eta, p.mus, p.mud};
  }
  // e = 1: no damping (alpha = 0), so the batched loop skips eta's square root
  static constexpr bool UNDAMPED_PATH = true;
  static bool undamped(const Params &p) { return p.alpha == 0.0; }
  template <bool FRICTION, bool DAMPED = true>
  static GRANWAVE_INLINE ContactTerms terms(const Params &p, const ContactInput &c, double reff, double mij)
  {
    const HertzKinematics hk = hertz_kinematics<FRICTION, DAMPED>(p, c, reff, mij);
    const Kinematics &k = hk.k;    // field by field: GCC does not vectorise the aggregate copy
    return {{k.nx, k.ny, k.nz, k.overlap, k.fn, k.vtx, k.vty, k.vtz}, p.kt * hk.a, p.xgammat * hk.eta, hk.a};
  }
  template <int MODEL>
  static GRANWAVE_INLINE ContactStep step(const Params &p, const ContactInput &c, double reff, double mij,
                                          const TangentialState &stored, double dt)
  {
    return hertz_contact_step<MODEL>(p, c, reff, mij, stored, dt).step;
  }
  static GRANWAVE_INLINE double energy(const Params &p, double overlap, double reff, const Vec3 &spring)
  {
    return energy_at(p, overlap, contact_radius(reff, overlap), spring);
  }
  // the same at the contact radius a of ContactTerms::a (the batched loop: no square root)
  static GRANWAVE_INLINE double energy_at(const Params &p, double overlap, double a, const Vec3 &spring)
  {
    return hertz_energy(p, a, overlap, spring);
  }
  // (omega^2)^2 of this contact alone, omega^2 = max((3/2) kn, 3.5 kt) a / m_ij (the
  // tangent stiffnesses; 3.5 kt with the rotations of two spheres): squared, so
  // that the loops need no square root; minv = 1/m_ij
  static GRANWAVE_INLINE double contact_rate_squared(const Params &p, bool friction, double reff, double overlap,
                                                     double minv)
  {
    const double c = friction && 3.5 * p.kt > 1.5 * p.kn ? 3.5 * p.kt : 1.5 * p.kn;
    return c * c * reff * overlap * minv * minv;
  }
};

// The laws the pair styles are built of (explicit instantiations of the loops).
#define GRANWAVE_LAWS(X) X(LinearLaw) X(HertzLaw)

// A batch of contacts in structure-of-arrays form, for evaluating the law of
// tangential_force_half_step() over many contacts in one vectorised loop.
template <int N> struct ContactBatch {
  // in: branch x_i - x_j, a_i + a_j, v_i - v_j, w = a_i omega_i + a_j omega_j,
  // stored spring and state
  alignas(64) double dx[N], dy[N], dz[N], radsum[N];
  alignas(64) double vx[N], vy[N], vz[N], wx[N], wy[N], wz[N];
  // laws with PAIR only: in a_i a_j, m_i m_j, m_i + m_j; out (vectorised pass) R_ij and
  // m_ij (frictional passes: batch_force_rare reads them), the contact's
  // contact_rate_squared and its contact radius (ContactTerms::a)
  alignas(64) double rr[N], mm[N], ms[N], reff[N], mij[N], rate2[N], contact_radius[N];
  // (the history of contact k at [4k, 4k + 4): spring x, y, z, state, as the
  // SPRING_FRICTION history, so that it is copied whole)
  alignas(64) double stored[4 * N];
  // out: overlap, total force on i (eq. 1 + eq. 5 or 8), n x f_t (torques, eq. 4),
  // spring at t and state for the next step (the same records)
  alignas(64) double overlap[N], fx[N], fy[N], fz[N], tx[N], ty[N], tz[N];
  alignas(64) double next[4 * N];
  alignas(64) double energy[N];    // work: elastic energy (energy steps)
  alignas(64) int rare[N];    // work: tilted spring or sliding, done by the scalar law
};

// Pads contacts [0, count) to a whole number of LANES-wide vectors with copies of
// contact 0 (their results are not used), so that the vectorised law never runs
// its narrow epilogue; returns the padded count (at most N if N is a multiple).
template <int LANES, bool FRICTION, bool PAIR = false, int N>
GRANWAVE_INLINE int batch_pad(ContactBatch<N> &b, int count)
{
  const int padded = (count + LANES - 1) / LANES * LANES;
  for (int k = count; k < padded; k++) {
    b.dx[k] = b.dx[0];
    b.dy[k] = b.dy[0];
    b.dz[k] = b.dz[0];
    b.radsum[k] = b.radsum[0];
    b.vx[k] = b.vx[0];
    b.vy[k] = b.vy[0];
    b.vz[k] = b.vz[0];
    if (PAIR) {
      b.rr[k] = b.rr[0];
      b.mm[k] = b.mm[0];
      b.ms[k] = b.ms[0];
    }
    if (FRICTION) {
      b.wx[k] = b.wx[0];
      b.wy[k] = b.wy[0];
      b.wz[k] = b.wz[0];
      for (int m = 0; m < 4; m++) b.stored[4 * k + m] = b.stored[m];
    }
  }
  return padded;
}

// R_ij = a_i a_j/(a_i + a_j) (as effective_radius, to the last bit), m_ij = m_i m_j/(m_i + m_j)
// and 1/m_ij of contact k (laws with PAIR); the two masses from one division.
template <int N>
GRANWAVE_INLINE void batch_pair_scales(const ContactBatch<N> &b, int k, double &reff, double &mij, double &minv)
{
  reff = b.rr[k] / b.radsum[k];
  const double inv = 1.0 / (b.mm[k] * b.ms[k]);
  mij = b.mm[k] * b.mm[k] * inv;
  minv = b.ms[k] * b.ms[k] * inv;
}

// Contact k of a batch as the input of kinematics() and contact_step().
template <bool FRICTION, int N> inline ContactInput batch_input(const ContactBatch<N> &b, int k)
{
  const Vec3 branch = {b.dx[k], b.dy[k], b.dz[k]};
  return {branch, norm2(branch), b.radsum[k], {b.vx[k], b.vy[k], b.vz[k]},
          FRICTION ? Vec3{b.wx[k], b.wy[k], b.wz[k]} : Vec3{0.0, 0.0, 0.0}};
}

template <int N>
inline void batch_store(ContactBatch<N> &b, int k, const Kinematics &c, const Vec3 &ft,
                        const Vec3 &spring, double sliding)
{
  b.overlap[k] = c.overlap;
  b.fx[k] = c.fn * c.nx + ft.x;
  b.fy[k] = c.fn * c.ny + ft.y;
  b.fz[k] = c.fn * c.nz + ft.z;
  const Vec3 nxf = cross(c.n(), ft);
  b.tx[k] = nxf.x;
  b.ty[k] = nxf.y;
  b.tz[k] = nxf.z;
  b.next[4 * k] = spring.x;
  b.next[4 * k + 1] = spring.y;
  b.next[4 * k + 2] = spring.z;
  b.next[4 * k + 3] = sliding;
}

// The terms of contact k of a batch (kinematics, eq. 5's stiffness and damping with
// FRICTION), with R_ij, m_ij, the contact radius and the contact rate of laws with PAIR: the
// one prologue of the frictional passes (so that they give a contact the same values) and of
// the normal law's.
template <class Law, bool DAMPED, bool FRICTION = true, int N>
GRANWAVE_INLINE ContactTerms batch_terms(const typename Law::Params &p, ContactBatch<N> &b, int k)
{
  double reff = 0.0, mij = 0.0, minv = 0.0;
  if (Law::PAIR) batch_pair_scales(b, k, reff, mij, minv);
  if (Law::PAIR && FRICTION) b.reff[k] = reff, b.mij[k] = mij;    // for batch_force_rare
  const ContactTerms t = Law::template terms<FRICTION, DAMPED>(p, batch_input<FRICTION>(b, k), reff, mij);
  if (Law::PAIR) b.contact_radius[k] = t.a;
  if (Law::PAIR) b.rate2[k] = Law::contact_rate_squared(p, FRICTION, reff, t.k.overlap, minv);
  return t;
}

// Eqs. 2-8 for every contact of a batch with the scalar law's cases (rotate_spring's
// three, tangential_force's two) computed side by side and the one it takes kept:
// the same operations as Law::step, so its results to round-off, in one vectorised
// loop (a sqrt and two divisions more per contact than batch_force's common case).
// A contact of the common case (a spring of small tilt that sticks) gets the same
// operations as there, so the same results bit for bit in a batch of whole vectors (as
// the loops pad theirs: a narrow epilogue may contract differently).  Its terms are
// batch_terms, as the common pass's, so that it may run first.  Marks the rare contacts
// (b.rare) as the common pass does and returns their number.
template <bool SPRING, class Law, bool DAMPED = true, int N>
GRANWAVE_INLINE int batch_force_general(const typename Law::Params &p, ContactBatch<N> &b, int count, double dt)
{
  int rare = 0;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
  for (int k = 0; k < count; k++) {
    const ContactTerms t = batch_terms<Law, DAMPED>(p, b, k);
    const Kinematics &c = t.k;
    Vec3 spring = {0.0, 0.0, 0.0};
    bool large_tilt = false;
    if (SPRING) {    // eq. 2 (rotate_spring), then eq. 6
      const Vec3 stored = {b.stored[4 * k], b.stored[4 * k + 1], b.stored[4 * k + 2]};
      const double len2 = norm2(stored);
      const double s = dot(c.n(), stored);
      const Vec3 proj = stored - s * c.n();
      const double proj2 = norm2(proj);
      const double tilted = proj2 <= 1e-24 * len2 ? 0.0 : std::sqrt(len2 / (proj2 > 0.0 ? proj2 : 1.0));
      large_tilt = !small_tilt(s * s, len2);
      const double scale = large_tilt ? tilted : small_tilt_scale(s * s, len2);
      spring = scale * proj + dt * c.vt();
    }
    const Vec3 test = -1.0 * (t.kt * spring + t.gammat * c.vt());    // eq. 5
    const double test2 = norm2(test);
    const double fabsn = std::fabs(c.fn);
    const double limit = coulomb_limit(p, b.stored[4 * k + 3], fabsn);
    const bool sliding = test2 > limit * limit;
    // eqs. 7, 8 (slide())
    const double fd = p.mud * fabsn;
    const Vec3 dir = (1.0 / std::sqrt(sliding ? test2 : 1.0)) * test;
    const Vec3 fslide = fd * dir;
    const Vec3 sslide = SPRING && t.kt > 0.0 ? (-1.0 / t.kt) * (fd * dir + t.gammat * c.vt()) : Vec3{0.0, 0.0, 0.0};
    const Vec3 ft = {sliding ? fslide.x : test.x, sliding ? fslide.y : test.y, sliding ? fslide.z : test.z};
    const Vec3 next = {sliding ? sslide.x : spring.x, sliding ? sslide.y : spring.y,
                       sliding ? sslide.z : spring.z};
    batch_store(b, k, c, ft, next, sliding ? 1.0 : 0.0);
    b.rare[k] = large_tilt || sliding;
    rare += b.rare[k];
  }
  return rare;
}

// The rare contacts of a batch (b.rare): the one contact step of the scalar loop.
template <bool SPRING, class Law, int N>
GRANWAVE_INLINE void batch_force_rare(const typename Law::Params &p, ContactBatch<N> &b, int count, double dt)
{
  for (int k = 0; k < count; k++) {
    if (!b.rare[k]) continue;
    const ContactStep t = Law::template step<SPRING ? SPRING_FRICTION : DASHPOT_FRICTION>(
        p, batch_input<true>(b, k), Law::PAIR ? b.reff[k] : 0.0, Law::PAIR ? b.mij[k] : 0.0,
        {SPRING ? Vec3{b.stored[4 * k], b.stored[4 * k + 1], b.stored[4 * k + 2]} : Vec3{0.0, 0.0, 0.0},
         b.stored[4 * k + 3]},
        dt);
    batch_store(b, k, t.k, t.ft, t.next.spring, t.next.sliding);
  }
}

// Eqs. 1-8 for contacts [0, count) of a batch, one set of coefficients of the
// law Law, with the half-step order of tangential_force_half_step(); SPRING =
// false: kt = 0, no spring (the dashpot law).  One vectorised pass for the
// common contact (a spring of small tilt that sticks), then the scalar law for
// the rare others, or batch_force_general when they are a quarter of the batch
// or more.  mostly_rare (in: so was the last batch; out: so is this one) starts with
// batch_force_general, which gives the common contacts the common pass's results bit
// for bit, then the scalar law for the rare ones if they are under a quarter: the same
// results either way, one pass fewer in a flow whose contacts slide.  Inlined always
// (GRANWAVE_INLINE), so that it is compiled for the instruction set of its caller.
template <bool SPRING, class Law, bool DAMPED, int N>
GRANWAVE_INLINE void batch_force_of(const typename Law::Params &law, ContactBatch<N> &b, int count, double dt,
                                    bool &mostly_rare)
{
  const typename Law::Params p = law;    // a local copy: its fields stay in registers
  int rare = 0;
  if (!mostly_rare) {
    // branch-free, vectorised by GCC -O3 with -fno-trapping-math
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
    for (int k = 0; k < count; k++) {
      const ContactTerms t = batch_terms<Law, DAMPED>(p, b, k);
      const Kinematics &c = t.k;
      Vec3 spring = {0.0, 0.0, 0.0};
      bool tilted = false;
      if (SPRING) {
        const Vec3 stored = {b.stored[4 * k], b.stored[4 * k + 1], b.stored[4 * k + 2]};
        const double len2 = norm2(stored);
        const double s = dot(c.n(), stored);
        tilted = !small_tilt(s * s, len2);
        spring = small_tilt_scale(s * s, len2) * (stored - s * c.n()) + dt * c.vt();    // eqs. 2, 6
      }
      const Vec3 test = -1.0 * (t.kt * spring + t.gammat * c.vt());    // eq. 5
      const double limit = coulomb_limit(p, b.stored[4 * k + 3], std::fabs(c.fn));
      const bool sliding = norm2(test) > limit * limit;
      b.rare[k] = tilted || sliding;
      rare += b.rare[k];
      batch_store(b, k, c, test, spring, 0.0);    // case (1)
    }
  }
  // many (flows, compression): all of eqs. 2-8 vectorised; then the scalar law for the rare
  // contacts if they are fewer than a quarter (one call of each: each pass inlined once)
  if (mostly_rare || 4 * rare >= count) rare = batch_force_general<SPRING, Law, DAMPED>(p, b, count, dt);
  mostly_rare = 4 * rare >= count;
  if (rare > 0 && !mostly_rare) batch_force_rare<SPRING, Law>(p, b, count, dt);
}
template <bool SPRING, class Law = LinearLaw, int N>
GRANWAVE_INLINE void batch_force(const typename Law::Params &law, ContactBatch<N> &b, int count, double dt,
                                 bool &mostly_rare)
{
  if constexpr (Law::UNDAMPED_PATH)
    if (Law::undamped(law)) return batch_force_of<SPRING, Law, false>(law, b, count, dt, mostly_rare);
  batch_force_of<SPRING, Law, true>(law, b, count, dt, mostly_rare);
}
template <bool SPRING, class Law = LinearLaw, int N>
GRANWAVE_INLINE void batch_force(const typename Law::Params &law, ContactBatch<N> &b, int count, double dt)
{
  bool mostly_rare = false;
  batch_force<SPRING, Law>(law, b, count, dt, mostly_rare);
}

// The normal law alone (frictionless contacts) for contacts [0, count): overlap and force on i.
template <class Law, bool DAMPED, int N>
GRANWAVE_INLINE void batch_normal_force_of(const typename Law::Params &law, ContactBatch<N> &b, int count)
{
  const typename Law::Params p = law;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
  for (int k = 0; k < count; k++) {
    const ContactTerms t = batch_terms<Law, DAMPED, false>(p, b, k);
    const Kinematics &c = t.k;
    b.overlap[k] = c.overlap;
    b.fx[k] = c.fn * c.nx;
    b.fy[k] = c.fn * c.ny;
    b.fz[k] = c.fn * c.nz;
  }
}
template <class Law = LinearLaw, int N>
GRANWAVE_INLINE void batch_normal_force(const typename Law::Params &law, ContactBatch<N> &b, int count)
{
  if constexpr (Law::UNDAMPED_PATH)
    if (Law::undamped(law)) return batch_normal_force_of<Law, false>(law, b, count);
  batch_normal_force_of<Law, true>(law, b, count);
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
