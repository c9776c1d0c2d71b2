/* ----------------------------------------------------------------------
   granwave - the force loop of pair_style gran/hooke/stickslip, included by
   pair_gran_hooke_stickslip.cpp once per instruction set (GW_EVAL, GW_TARGET).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FLAT_PAIRS
#define GRANWAVE_FLAT_PAIRS
// A dilute list (fewer than FLAT_PAIRS_PER_ATOM pairs per atom: a pour, a granular
// gas, a loose packing) is run over its pairs i, j, jj (list order), without the
// per-atom loop's overhead and mispredicted loop exits.  Made again when the list is
// new, with the fraction c of its pairs in contact then (FLAT_FILTER_CONTACTS).  A list
// of up to FLAT_PAIRS_PER_ATOM_MAX pairs per atom gets them too if the loop over its
// atoms could mispredict more than FLAT_TRIAL_MISPREDICTED branches per pair (one loop
// exit per atom, 1/ppa, and the rarer of contact or not, min(c, 1 - c)): the batched loop
// runs it over its pairs or its atoms, whichever it timed faster (LoopTrial).  A dense
// packing (6 pairs per atom with the skin, all in contact: 0.17) stays with its atoms,
// which the loop over its pairs is 1.5x slower on.
static constexpr int FLAT_PAIRS_PER_ATOM = 4;
static constexpr int FLAT_PAIRS_PER_ATOM_MAX = 8;
static constexpr double FLAT_TRIAL_MISPREDICTED = 0.25;
// The batched loop over a dilute list with fewer than this fraction of its pairs in
// contact (a gas, a pour) branches on contact or not, which it predicts; one with more
// (a loose packing: half of them) finds each batch's contacts first, without that branch.
static constexpr double FLAT_FILTER_CONTACTS = 0.1;
template <class FLAT>
static void flat_pairs_of(const NeighList *list, bigint ncalls, FLAT &flat, const double *const *x,
                          const double *radius)
{
  if (list->inum == 0 || ncalls == flat.ncalls) return;
  flat.ncalls = ncalls;
  bigint npairs = 0;
  for (int ii = 0; ii < list->inum; ii++) npairs += list->numneigh[list->ilist[ii]];
  const double ppa = double(npairs) / double(list->inum);
  flat.dilute = ppa < FLAT_PAIRS_PER_ATOM;
  // the pairs copied in the walk that counts the contacts, kept if the loop may run over them
  const bool copy = ppa < FLAT_PAIRS_PER_ATOM_MAX;
  flat.ij.clear();
  flat.touch.clear();    // made by the first pass that branches on contact or not
  flat.either = false;
  flat.contact_fraction = 0.0;
  if (!copy) return;    // its atoms' loop
  flat.ij.resize(3 * npairs);
  int *ij = flat.ij.data();
  bigint in = 0;    // pairs in contact now
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double radsum = radius[i] + radius[j];
      in += dx * dx + dy * dy + dz * dz < radsum * radsum;
      ij[0] = i, ij[1] = j, ij[2] = jj, ij += 3;
    }
  }
  const double c = npairs > 0 ? double(in) / double(npairs) : 0.0;
  flat.contact_fraction = c;
  flat.either = !flat.dilute && 1.0 / ppa + MIN(c, 1.0 - c) > FLAT_TRIAL_MISPREDICTED;
  if (!flat.dilute && !flat.either) flat.ij.clear();
}

// The touch flags' pointers of the pairs (fix history's pages), for the loop that branches
// on contact or not: made at its first pass over a new list.
template <class FLAT> static void flat_touch_of(FLAT &flat, int **firsttouch)
{
  const size_t npairs = flat.ij.size() / 3;
  if (flat.touch.size() == npairs) return;
  flat.touch.resize(npairs);
  for (size_t p = 0; p < npairs; p++) flat.touch[p] = &firsttouch[flat.ij[3 * p]][flat.ij[3 * p + 2]];
}
#endif

/* ----------------------------------------------------------------------
   One pass over the half list with the normal law LAW (granwave::LinearLaw,
   granwave::HertzLaw) and its coefficient table (ntypes+1)^2.  MODEL fixes at
   compile time what is done:
   FRICTIONLESS: eq. 1 only, no history, no rotations.
   DASHPOT_FRICTION: eqs. 3-8 with kt = 0, history = stick/slip state.
   SPRING_FRICTION: eqs. 1-8, history = spring xi (3) + state.
   EVFLAG: EV_NONE, EV_GENERIC (Pair::ev_tally_xyz), EV_GLOBAL (GW_BATCH only: the
   global energy and virial and the per-atom virial if asked) or EV_VATOM (only the
   per-atom virial, as compute stress/layer asks: tallied inline).
------------------------------------------------------------------------- */

#ifndef GW_NO_EVAL
template <class LAW, int MODEL, int NEWTON, int EVFLAG, int ONETYPE>
GW_TARGET void PairGranwaveHookeStickslip::GW_EVAL(const typename LAW::Params *const coeff_table)
{
  using Params = typename LAW::Params;
  if (list->inum == 0) return;
  // LAMMPS stores per-atom 3-vectors contiguously: index them directly
  const Vec3 *_noalias const x = reinterpret_cast<const Vec3 *>(atom->x[0]);
  const Vec3 *_noalias const v = reinterpret_cast<const Vec3 *>(atom->v[0]);
  Vec3 *_noalias const f = reinterpret_cast<Vec3 *>(atom->f[0]);
  const Vec3 *_noalias const omega = MODEL ? reinterpret_cast<const Vec3 *>(atom->omega[0]) : nullptr;
  Vec3 *_noalias const torque = MODEL ? reinterpret_cast<Vec3 *>(atom->torque[0]) : nullptr;
  // members read once: the history stores below may alias them for the compiler
  const int ntypes1 = atom_ntypes + 1;
  const Params onelaw = coeff_table[1 * ntypes1 + 1];    // one atom type: hoisted
  const double *radius = atom->radius;
  const double *rmass = LAW::PAIR ? atom->rmass : nullptr;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int history_update = (update->setupflag == 0);    // run 0 leaves the springs alone
  // = size_history (init_style): a constant, so that zeroing a record is a few stores, not a memset call
  constexpr int stride = granwave::history_size(MODEL);
  const double dt_step = history_update ? dt : 0.0;    // setup: no increment
  const int energy = eflag_either;
  double (*const vatom_)[6] = EVFLAG == EV_VATOM ? reinterpret_cast<double (*)[6]>(vatom[0]) : nullptr;
  double rate2_max = 0.0;    // LAW::PAIR: the stiffest contact (contact_rate_squared)

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = MODEL ? fix_history->firstflag : nullptr;
  double **firsthistory = MODEL ? fix_history->firstvalue : nullptr;

  // a dilute list on a step without tallies: one loop over its pairs (flat_pairs_of),
  // each contact's force and torque added to i and j at once (another order of the sums)
  if (EVFLAG == EV_NONE) flat_pairs_of(list, neighbor->ncalls, flat_pairs, atom->x, atom->radius);
  const bool flat = EVFLAG == EV_NONE && inum > 0 && flat_pairs.dilute;
  const int npairs = flat ? static_cast<int>(flat_pairs.ij.size() / 3) : 0;
  for (int p = 0; p < npairs; p++) {
    const int i = flat_pairs.ij[3 * p], j = flat_pairs.ij[3 * p + 1], jj = flat_pairs.ij[3 * p + 2];
    const double delx = x[i].x - x[j].x;
    const double dely = x[i].y - x[j].y;
    const double delz = x[i].z - x[j].z;
    const double rsq = delx * delx + dely * dely + delz * delz;
    const double radi = radius[i], radj = radius[j];
    const double radsum = radi + radj;
    double *h = MODEL ? &firsthistory[i][stride * jj] : nullptr;
    if (rsq >= radsum * radsum) {
      if (MODEL && firsttouch[i][jj]) {    // a contact that ended (as below)
        firsttouch[i][jj] = 0;
        for (int m = 0; m < stride; m++) h[m] = 0.0;
      }
      continue;
    }
    if (__builtin_expect(rsq == 0.0, 0)) coincident(i, j);
    const Params &pp = ONETYPE ? onelaw : coeff_table[type[i] * ntypes1 + type[j]];
    const granwave::ContactInput in = {{delx, dely, delz}, rsq, radsum, v[i] - v[j],
                                       MODEL ? granwave::lever_sum(radi * omega[i], radj, omega[j])
                                             : Vec3{0.0, 0.0, 0.0}};
    const double reff = LAW::PAIR ? granwave::effective_radius(radi, radj) : 0.0;
    const double mij = LAW::PAIR ? rmass[i] * rmass[j] / (rmass[i] + rmass[j]) : 0.0;
    const granwave::ContactStep c = LAW::template step<MODEL>(pp, in, reff, mij, granwave::load_history<MODEL>(h),
                                                              dt_step);    // eqs. 1-8
    if (__builtin_expect(c.k.overlap > UNSTABLE_OVERLAP * MIN(radi, radj), 0))
      unstable_contact(i, j, c.k.overlap);
    if (LAW::PAIR) rate2_max = MAX(rate2_max, LAW::contact_rate_squared(pp, MODEL, reff, c.k.overlap, 1.0 / mij));
    if (MODEL) {
      firsttouch[i][jj] = 1;
      if (history_update) granwave::store_history<MODEL>(h, c.next);
      torque[i].x -= radi * c.nxf.x;    // eq. 4, as below
      torque[i].y -= radi * c.nxf.y;
      torque[i].z -= radi * c.nxf.z;
      if (NEWTON || j < nlocal) {
        torque[j].x -= radj * c.nxf.x;
        torque[j].y -= radj * c.nxf.y;
        torque[j].z -= radj * c.nxf.z;
      }
    }
    f[i].x += c.force.x;
    f[i].y += c.force.y;
    f[i].z += c.force.z;
    if (NEWTON || j < nlocal) {
      f[j].x -= c.force.x;
      f[j].y -= c.force.y;
      f[j].z -= c.force.z;
    }
  }

  for (int ii = 0; ii < inum && !flat; ii++) {
    const int i = ilist[ii];
    const int jnum = numneigh[i];
    if (jnum == 0) continue;    // dilute scenes: most atoms of a half list
    const double xi = x[i].x, yi = x[i].y, zi = x[i].z;
    const double radi = radius[i];
    const int itype = type[i];
    const Params *lawrow = &coeff_table[itype * ntypes1];
    const int *jlist = firstneigh[i];
    int *touch = MODEL ? firsttouch[i] : nullptr;
    double *allhistory = MODEL ? firsthistory[i] : nullptr;
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    double txi = 0.0, tyi = 0.0, tzi = 0.0;
    double vi[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};    // EV_VATOM: 2 x virial of atom i

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j].x;
      const double dely = yi - x[j].y;
      const double delz = zi - x[j].z;
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = radius[j];
      const double radsum = radi + radj;

      if (rsq >= radsum * radsum) {
        // a contact that ended: its history zeroed (LAMMPS' neighbour history zeroes
        // the pairs not touching when it builds the list, so the others are zero)
        if (MODEL && touch[jj]) {
          touch[jj] = 0;
          double *h = &allhistory[stride * jj];
          for (int m = 0; m < stride; m++) h[m] = 0.0;
        }
        continue;
      }
      if (__builtin_expect(rsq == 0.0, 0)) coincident(i, j);

      const Params &p = ONETYPE ? onelaw : lawrow[type[j]];
      double *h = MODEL ? &allhistory[stride * jj] : nullptr;
      const granwave::ContactInput in = {{delx, dely, delz}, rsq, radsum, v[i] - v[j],
                                         MODEL ? granwave::lever_sum(radi * omega[i], radj, omega[j])
                                               : Vec3{0.0, 0.0, 0.0}};
      const double reff = LAW::PAIR ? granwave::effective_radius(radi, radj) : 0.0;
      const double mij = LAW::PAIR ? rmass[i] * rmass[j] / (rmass[i] + rmass[j]) : 0.0;
      const granwave::ContactStep c = LAW::template step<MODEL>(p, in, reff, mij, granwave::load_history<MODEL>(h),
                                                                dt_step);    // eqs. 1-8
      const double overlap = c.k.overlap;
      if (__builtin_expect(overlap > UNSTABLE_OVERLAP * MIN(radi, radj), 0))
        unstable_contact(i, j, overlap);
      if (LAW::PAIR) rate2_max = MAX(rate2_max, LAW::contact_rate_squared(p, MODEL, reff, overlap, 1.0 / mij));
      const Vec3 fpair = c.force;

      if (MODEL) {
        touch[jj] = 1;
        if (history_update) granwave::store_history<MODEL>(h, c.next);
        // torques with lever arms a_i, a_j (eq. 4): t_i = -a_i n x f_t
        const Vec3 nxf = c.nxf;
        txi -= radi * nxf.x;
        tyi -= radi * nxf.y;
        tzi -= radi * nxf.z;
        if (NEWTON || j < nlocal) {
          torque[j].x -= radj * nxf.x;
          torque[j].y -= radj * nxf.y;
          torque[j].z -= radj * nxf.z;
        }
      }

      fxi += fpair.x;
      fyi += fpair.y;
      fzi += fpair.z;
      if (NEWTON || j < nlocal) {
        f[j].x -= fpair.x;
        f[j].y -= fpair.y;
        f[j].z -= fpair.z;
      }
      if (EVFLAG == EV_VATOM) {
        tally_pair_virial(vi, (NEWTON || j < nlocal) ? vatom_[j] : nullptr, delx, dely, delz,
                          fpair.x, fpair.y, fpair.z);
      } else if (EVFLAG == EV_GENERIC) {
        // the elastic energy, with the spring at t
        const double evdwl = energy ? LAW::energy(p, overlap, reff,
                                                  MODEL == SPRING_FRICTION ? c.next.spring : Vec3{0.0, 0.0, 0.0})
                                    : 0.0;
        ev_tally_xyz(i, j, nlocal, NEWTON, evdwl, 0.0, fpair.x, fpair.y, fpair.z, delx, dely, delz);
      }
    }
    f[i].x += fxi;
    f[i].y += fyi;
    f[i].z += fzi;
    if (MODEL) {
      torque[i].x += txi;
      torque[i].y += tyi;
      torque[i].z += tzi;
    }
    if (EVFLAG == EV_VATOM)
      for (int m = 0; m < 6; m++) vatom_[i][m] += 0.5 * vi[m];
  }
  contact_rate2_max = rate2_max;
}

#endif

/* ----------------------------------------------------------------------
   The laws for one atom type in batches: gather the inputs of BATCH contacts
   (an atom's contacts may span two batches) into arrays, evaluate eq. 1 or
   eqs. 1-8 over them in one vectorised loop (granwave::batch_normal_force,
   granwave::batch_force), then scatter the forces, torques and history.
   Same results as GW_EVAL to round-off.
------------------------------------------------------------------------- */

template <class LAW, int MODEL, int NEWTON, int EVFLAG>
GW_TARGET void PairGranwaveHookeStickslip::GW_BATCH(const typename LAW::Params *const coeff_table)
{
  constexpr int BATCH = 64;
  constexpr int PREFETCH = 8;
  static_assert(BATCH % GW_LANES == 0, "padding stays within the batch");
  constexpr bool FRICTION = MODEL != FRICTIONLESS;
  granwave::ContactBatch<BATCH> b;
  int bi[BATCH], bj[BATCH] = {};    // bj zeroed: the virial pass reads whole vectors
  double *bh[BATCH];    // history of each contact

  const Vec3 *_noalias const x = reinterpret_cast<const Vec3 *>(atom->x[0]);
  const Vec3 *_noalias const v = reinterpret_cast<const Vec3 *>(atom->v[0]);
  Vec3 *_noalias const f = reinterpret_cast<Vec3 *>(atom->f[0]);
  const Vec3 *_noalias const omega = FRICTION ? reinterpret_cast<const Vec3 *>(atom->omega[0]) : nullptr;
  Vec3 *_noalias const torque = FRICTION ? reinterpret_cast<Vec3 *>(atom->torque[0]) : nullptr;
  // EV_GLOBAL: the global energy and virial (as Pair::ev_tally_xyz) and the per-atom
  // virial if asked, summed here and added at the end
  const bool tally_atom = EVFLAG == EV_VATOM || (EVFLAG == EV_GLOBAL && vflag_atom);
  const bool tally_energy = EVFLAG == EV_GLOBAL && eflag_global;
  const bool tally_virial = EVFLAG == EV_GLOBAL && vflag_global;
  double (*const vatom_)[6] = tally_atom ? reinterpret_cast<double (*)[6]>(vatom[0]) : nullptr;
  alignas(64) double half_w[6][BATCH];    // per-atom virial: half r_ij (x) f_ij of each contact
  double energy_sum = 0.0, virial_sum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  double scalar_law_sum = 0.0;    // EV_GLOBAL: contacts the vectorised pass left to the scalar law
  // EV_GLOBAL energy steps of a run (not setup, whose history stays as it was): the
  // census of count_contacts, contacts and sliding ones, counted here
  const bool census = tally_energy && update->setupflag == 0;
  double contact_sum = 0.0, sliding_sum = 0.0;
  double rate2_max = 0.0;    // LAW::PAIR: the stiffest contact (contact_rate_squared)
  const typename LAW::Params law1 = coeff_table[1 * (atom_ntypes + 1) + 1];
  const double *radius = atom->radius;
  const double *rmass = LAW::PAIR ? atom->rmass : nullptr;
  const int nlocal = atom->nlocal;
  const int history_update = (update->setupflag == 0);
  // = size_history (init_style): a constant, so that zeroing a record is a few stores, not a memset call
  constexpr int stride = granwave::history_size(MODEL);
  const double dt_step = history_update ? dt : 0.0;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = FRICTION ? fix_history->firstflag : nullptr;
  double **firsthistory = FRICTION ? fix_history->firstvalue : nullptr;

  int count = 0;
  // inlined: a lambda does not inherit GW_TARGET
  auto flush = [&]() __attribute__((always_inline)) {
    // whole vectors: the tail repeats contact 0 (results unused)
    const int padded = granwave::batch_pad<GW_LANES, FRICTION, LAW::PAIR>(b, count);
    if constexpr (FRICTION)
      granwave::batch_force<MODEL == SPRING_FRICTION, LAW>(law1, b, padded, dt_step, batch_mostly_rare);
    else
      granwave::batch_normal_force<LAW>(law1, b, padded);
    if (tally_energy) {    // the spring at t; vectorised beside the law
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
      for (int c = 0; c < padded; c++)
        b.energy[c] = LAW::energy_at(law1, b.overlap[c], LAW::PAIR ? b.contact_radius[c] : 0.0,
                                  MODEL == SPRING_FRICTION ? Vec3{b.next[4 * c], b.next[4 * c + 1], b.next[4 * c + 2]}
                                                           : Vec3{0.0, 0.0, 0.0});
    }
    // EV_GLOBAL: each contact's share, halved where j is a ghost with newton off
    // (ev_tally_xyz's halves), none for the padding; then the global virial r_ij (x) f_ij,
    // the energy, the contacts left to the scalar law and the census, each summed in
    // GW_LANES lanes in a vectorised pass of its own (no test inside a pass)
    alignas(64) double share[BATCH];
    if (EVFLAG == EV_GLOBAL)
      for (int c = 0; c < padded; c++) share[c] = (c < count) * ((NEWTON || bj[c] < nlocal) ? 1.0 : 0.5);
    auto lane_sum = [&](auto term) __attribute__((always_inline)) {
      alignas(64) double lane[GW_LANES] = {};
      for (int c0 = 0; c0 < padded; c0 += GW_LANES)
        for (int l = 0; l < GW_LANES; l++) lane[l] += share[c0 + l] * term(c0 + l);
      double sum = 0.0;
      for (int l = 0; l < GW_LANES; l++) sum += lane[l];
      return sum;
    };
    if (EVFLAG == EV_GLOBAL && tally_virial) {
      alignas(64) double lane[6][GW_LANES] = {};
      for (int c0 = 0; c0 < padded; c0 += GW_LANES)
        for (int l = 0; l < GW_LANES; l++) {
          const int c = c0 + l;
          lane[0][l] += share[c] * (b.dx[c] * b.fx[c]);
          lane[1][l] += share[c] * (b.dy[c] * b.fy[c]);
          lane[2][l] += share[c] * (b.dz[c] * b.fz[c]);
          lane[3][l] += share[c] * (b.dx[c] * b.fy[c]);
          lane[4][l] += share[c] * (b.dx[c] * b.fz[c]);
          lane[5][l] += share[c] * (b.dy[c] * b.fz[c]);
        }
      for (int m = 0; m < 6; m++)
        for (int l = 0; l < GW_LANES; l++) virial_sum[m] += lane[m][l];
    }
    if (EVFLAG == EV_GLOBAL && tally_energy) energy_sum += lane_sum([&](int c) { return b.energy[c]; });
    if (EVFLAG == EV_GLOBAL && FRICTION) scalar_law_sum += lane_sum([&](int c) { return double(b.rare[c]); });
    if (EVFLAG == EV_GLOBAL && census) {
      contact_sum += lane_sum([&](int) { return 1.0; });
      if (FRICTION) sliding_sum += lane_sum([&](int c) { return b.next[4 * c + 3] != 0.0 ? 1.0 : 0.0; });
    }
    // the per-atom virial: half of r_ij (x) f_ij to i and to j (ev_tally_xyz), in one
    // vectorised pass (halving is exact: the sums equal half the summed products)
    if (tally_atom)
      for (int c = 0; c < padded; c++) {
        half_w[0][c] = 0.5 * (b.dx[c] * b.fx[c]);
        half_w[1][c] = 0.5 * (b.dy[c] * b.fy[c]);
        half_w[2][c] = 0.5 * (b.dz[c] * b.fz[c]);
        half_w[3][c] = 0.5 * (b.dx[c] * b.fy[c]);
        half_w[4][c] = 0.5 * (b.dx[c] * b.fz[c]);
        half_w[5][c] = 0.5 * (b.dy[c] * b.fz[c]);
      }
    // scatter; consecutive contacts of one atom i are summed first, as in GW_EVAL
    // (in two parts if they span two batches)
    int k = 0;
    while (k < count) {
      const int i = bi[k];
      const double radi = radius[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
      // the virial of atom i (xx, yy, zz, xy, xz, yz): scalars, so that they stay in registers
      double vi0 = 0.0, vi1 = 0.0, vi2 = 0.0, vi3 = 0.0, vi4 = 0.0, vi5 = 0.0;
      for (; k < count && bi[k] == i; k++) {
        const int j = bj[k];
        const double radj = radius[j];
        if (__builtin_expect(b.overlap[k] > UNSTABLE_OVERLAP * MIN(radi, radj), 0))
          unstable_contact(i, j, b.overlap[k]);
        if (LAW::PAIR)
          rate2_max = MAX(rate2_max, b.rate2[k]);
        if (FRICTION && history_update)
          granwave::store_history<MODEL>(bh[k], &b.next[4 * k]);
        fxi += b.fx[k];
        fyi += b.fy[k];
        fzi += b.fz[k];
        if (FRICTION) {
          // torques with lever arms a_i, a_j (eq. 4): t_i = -a_i n x f_t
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
        if (tally_atom) {
          const double w0 = half_w[0][k], w1 = half_w[1][k], w2 = half_w[2][k];
          const double w3 = half_w[3][k], w4 = half_w[4][k], w5 = half_w[5][k];
          vi0 += w0, vi1 += w1, vi2 += w2, vi3 += w3, vi4 += w4, vi5 += w5;
          if (NEWTON || j < nlocal) {
            double *vj = vatom_[j];
            vj[0] += w0, vj[1] += w1, vj[2] += w2, vj[3] += w3, vj[4] += w4, vj[5] += w5;
          }
        }
      }
      f[i].x += fxi;
      f[i].y += fyi;
      f[i].z += fzi;
      if (FRICTION) {
        torque[i].x += txi;
        torque[i].y += tyi;
        torque[i].z += tzi;
      }
      if (tally_atom)
        vatom_[i][0] += vi0, vatom_[i][1] += vi1, vatom_[i][2] += vi2, vatom_[i][3] += vi3,
            vatom_[i][4] += vi4, vatom_[i][5] += vi5;
    }
    count = 0;
  };

  // A contact into the batch: delx... = x_i - x_j, vi = v_i, wi = a_i omega_i, h its history.
  auto gather = [&](int i, int j, double delx, double dely, double delz, double radi, double radj,
                    const Vec3 &vi, const Vec3 &wi, double *h) __attribute__((always_inline)) {
    const int k = count++;
    b.dx[k] = delx;
    b.dy[k] = dely;
    b.dz[k] = delz;
    b.radsum[k] = radi + radj;
    b.vx[k] = vi.x - v[j].x;
    b.vy[k] = vi.y - v[j].y;
    b.vz[k] = vi.z - v[j].z;
    if (LAW::PAIR) {
      b.rr[k] = radi * radj;    // R_ij and m_ij from them in the vectorised pass
      b.mm[k] = rmass[i] * rmass[j];
      b.ms[k] = rmass[i] + rmass[j];
    }
    if (FRICTION) {
      const Vec3 w = granwave::lever_sum(wi, radj, omega[j]);
      b.wx[k] = w.x;
      b.wy[k] = w.y;
      b.wz[k] = w.z;
      granwave::load_history<MODEL>(h, &b.stored[4 * k]);
      bh[k] = h;
    }
    bi[k] = i;
    bj[k] = j;
  };

  // The gathering loops stop when the batch is full and resume where they stopped
  // (pair p; atom ii at neighbour jj0), so that the flush is outside them and the
  // atom's values stay in registers.  The batches are the same as gathering on.
  // A dilute list: one loop over its pairs (flat_pairs_of), the same contacts in
  // the same order as the loop over the atoms below, so the same results.
  // Its pairs in contact are found first, a batch's worth at a time, without a branch on
  // contact or not (kept by n += in): a list of half contacts would mispredict it about
  // every other pair. Then they are gathered.
  flat_pairs_of(list, neighbor->ncalls, flat_pairs, atom->x, atom->radius);
  // 4-7 pairs per atom: over the pairs or the atoms, as timed (the same batches either way)
  const bool either = inum > 0 && flat_pairs.either;
  const bool flat = inum > 0 && (flat_pairs.dilute || (either && loop_trial.over_pairs()));
  const bool timing = either && !update->setupflag;
  const double started = timing ? seconds_now() : 0.0;
  const int npairs = flat ? static_cast<int>(flat_pairs.ij.size() / 3) : 0;
  const bool branching = flat_pairs.contact_fraction < FLAT_FILTER_CONTACTS;
  int in_contact[BATCH];
  if (FRICTION && branching && npairs > 0) flat_touch_of(flat_pairs, firsttouch);
  for (int p = 0; p < npairs && branching;) {    // as below, branching on contact or not
    const int *pair = flat_pairs.ij.data();
    int *const *touches = FRICTION ? flat_pairs.touch.data() : nullptr;
    for (; p < npairs && count < BATCH; p++) {
      const int i = pair[3 * p], j = pair[3 * p + 1], jj = pair[3 * p + 2];
      const double delx = x[i].x - x[j].x;
      const double dely = x[i].y - x[j].y;
      const double delz = x[i].z - x[j].z;
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radi = radius[i], radj = radius[j];
      const double radsum = radi + radj;
      int *touch = FRICTION ? touches[p] : nullptr;
      if (rsq >= radsum * radsum) {
        if (FRICTION && *touch) {    // a contact that ended (as below)
          *touch = 0;
          double *h = &firsthistory[i][stride * jj];
          for (int m = 0; m < stride; m++) h[m] = 0.0;
        }
        continue;
      }
      double *h = FRICTION ? &firsthistory[i][stride * jj] : nullptr;
      if (__builtin_expect(rsq == 0.0, 0)) coincident(i, j);
      if (FRICTION) *touch = 1;
      gather(i, j, delx, dely, delz, radi, radj, v[i], FRICTION ? radi * omega[i] : Vec3{0.0, 0.0, 0.0}, h);
    }
    if (count > 0) flush();
  }
  for (int p = 0; p < npairs && !branching;) {
    const int *pair = flat_pairs.ij.data();
    int n = 0;
    for (; p < npairs && n < BATCH; p++) {
      const int i = pair[3 * p], j = pair[3 * p + 1];
      const double delx = x[i].x - x[j].x;
      const double dely = x[i].y - x[j].y;
      const double delz = x[i].z - x[j].z;
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radsum = radius[i] + radius[j];
      const int in = rsq < radsum * radsum;
      in_contact[n] = p;
      n += in;
      if (FRICTION) {
        int *touch = &firsttouch[i][pair[3 * p + 2]];
        if (*touch & (in ^ 1)) {    // a contact that ended (as below)
          *touch = 0;
          double *h = &firsthistory[i][stride * pair[3 * p + 2]];
          for (int m = 0; m < stride; m++) h[m] = 0.0;
        }
      }
    }
    for (int c = 0; c < n; c++) {
      const int q = in_contact[c];
      const int i = pair[3 * q], j = pair[3 * q + 1], jj = pair[3 * q + 2];
      const double delx = x[i].x - x[j].x;
      const double dely = x[i].y - x[j].y;
      const double delz = x[i].z - x[j].z;
      if (__builtin_expect(delx * delx + dely * dely + delz * delz == 0.0, 0)) coincident(i, j);
      const double radi = radius[i];
      if (FRICTION) firsttouch[i][jj] = 1;
      gather(i, j, delx, dely, delz, radi, radius[j], v[i], FRICTION ? radi * omega[i] : Vec3{0.0, 0.0, 0.0},
             FRICTION ? &firsthistory[i][stride * jj] : nullptr);
    }
    if (count > 0) flush();
  }

  for (int ii = 0, jj0 = 0; ii < inum && !flat;) {
    for (; ii < inum; ii++, jj0 = 0) {
      const int i = ilist[ii];
      const int jnum = numneigh[i];
      if (jnum == 0) continue;    // dilute scenes: most atoms of a half list
      const double xi = x[i].x, yi = x[i].y, zi = x[i].z;
      const double radi = radius[i];
      const Vec3 vi = v[i];
      const Vec3 wi = FRICTION ? radi * omega[i] : Vec3{0.0, 0.0, 0.0};
      const int *jlist = firstneigh[i];
      int *touch = FRICTION ? firsttouch[i] : nullptr;
      double *allhistory = FRICTION ? firsthistory[i] : nullptr;
      if (jj0 == 0 && ii + PREFETCH < inum) {    // the data of a later atom, ahead of its use:
        const int ia = ilist[ii + PREFETCH];
        const int n_ahead = numneigh[ia];
        if (FRICTION)    // its history (the records of its contacts: at most 4 lines)
          for (int line = 0; line < 4 && 8 * line < stride * n_ahead; line++)
            __builtin_prefetch(firsthistory[ia] + 8 * line, 1, 0);
        if (n_ahead > 0) {    // its furthest neighbour's, most often that atom's first touch
          const int ja = firstneigh[ia][n_ahead - 1] & NEIGHMASK;
          __builtin_prefetch(&x[ja], 0, 0);
          __builtin_prefetch(&v[ja], 0, 0);
          __builtin_prefetch(&radius[ja], 0, 0);
          __builtin_prefetch(&f[ja], 1, 0);
          if (FRICTION) {
            __builtin_prefetch(&omega[ja], 0, 0);
            __builtin_prefetch(&torque[ja], 1, 0);
          }
          if (tally_atom) {    // 48 bytes: one or two cache lines
            __builtin_prefetch(&vatom_[ja][0], 1, 0);
            __builtin_prefetch(&vatom_[ja][5], 1, 0);
          }
        }
      }

      int jj = jj0;
      for (; jj < jnum && count < BATCH; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        const double delx = xi - x[j].x;
        const double dely = yi - x[j].y;
        const double delz = zi - x[j].z;
        const double rsq = delx * delx + dely * dely + delz * delz;
        const double radj = radius[j];
        const double radsum = radi + radj;
        double *h = FRICTION ? &allhistory[stride * jj] : nullptr;
        if (rsq >= radsum * radsum) {
          if (FRICTION && touch[jj]) {    // a contact that ended (as GW_EVAL)
            touch[jj] = 0;
            for (int m = 0; m < stride; m++) h[m] = 0.0;
          }
          continue;
        }
        if (__builtin_expect(rsq == 0.0, 0)) coincident(i, j);
        if (FRICTION) touch[jj] = 1;
        gather(i, j, delx, dely, delz, radi, radj, vi, wi, h);
      }
      if (count == BATCH) {    // full: atom ii continues at jj in the next batch
        jj0 = jj;
        if (jj == jnum) ii++, jj0 = 0;
        break;
      }
    }
    if (count > 0) flush();
  }
  if (timing) loop_trial.timed(flat, seconds_now() - started);
  contact_rate2_max = rate2_max;
  if (EVFLAG == EV_GLOBAL) {
    scalar_law_census = scalar_law_sum;
    if (census) {
      loop_census = true;
      pvector[0] = sliding_sum;
      pvector[1] = contact_sum;
      pvector[2] = scalar_law_sum;
    }
    eng_vdwl += energy_sum;
    for (int m = 0; m < 6; m++) virial[m] += virial_sum[m];
  }
}
