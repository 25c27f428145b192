/* pair_style granular/paper -- see README.md for the model and syntax.
   Built against the headers shipped with the LAMMPS PyPI wheel only. */

#include "pair_granular_paper.h"
#include "fix_paper_history.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

namespace {
constexpr double FOURTHIRDS = 4.0 / 3.0;
constexpr double TWOROOTFIVEBYSIX = 1.82574185835055380345;    // 2 sqrt(5/6)
constexpr double ROOTTHREEBYTWO = 1.22474487139158894067;      // sqrt(3/2)
constexpr double MY_PI = 3.14159265358979323846;
constexpr double EPSILON = 1e-10;
constexpr int NV = FixPaperHistory::NVAL;
constexpr int MAXP = FixPaperHistory::MAXPARTNER;

inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double len3(const double *a) { return sqrt(dot3(a, a)); }
inline void scale3(double s, double *a) { a[0] *= s; a[1] *= s; a[2] *= s; }
inline void scale3(double s, const double *a, double *b) { b[0] = s * a[0]; b[1] = s * a[1]; b[2] = s * a[2]; }
inline void add3(const double *a, const double *b, double *c) { c[0] = a[0] + b[0]; c[1] = a[1] + b[1]; c[2] = a[2] + b[2]; }
inline void sub3(const double *a, const double *b, double *c) { c[0] = a[0] - b[0]; c[1] = a[1] - b[1]; c[2] = a[2] - b[2]; }
inline void cross3(const double *a, const double *b, double *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
// project v onto the plane normal to unit vector n and restore its magnitude
inline void rotate_rescale_vec(double *v, const double *n)
{
  double tmp[3];
  double rsht = dot3(v, n);
  double shrmag = len3(v);
  scale3(rsht, n, tmp);
  sub3(v, tmp, v);
  double prjmag = len3(v);
  double s = (prjmag > 0) ? shrmag / prjmag : 0.0;
  scale3(s, v);
}
}    // namespace

/* ---------------------------------------------------------------------- */

PairGranularPaper::PairGranularPaper(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  single_extra = 4;
  svector = new double[single_extra];
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  restartinfo = 1;
  centroidstressflag = CENTROID_NOTAVAIL;

  E = nu = cor = mu = mur = etar = nullptr;
  rollmodel = nullptr;
  kn43 = kt8 = dampc = nullptr;
  maxrad = nullptr;
  tdamp_flag = 1;
  fncrit_mode = FNCRIT_CLIP;
  nmax_scratch = 0;
  new_np = nullptr;
  new_partner = nullptr;
  new_values = nullptr;
  fix_history = nullptr;
  std::string id = "GRANPAPER_HISTORY_" + std::to_string(instance_me);
  fix_id = utils::strdup(id);
}

PairGranularPaper::~PairGranularPaper()
{
  delete[] svector;
  if (fix_id && modify && modify->get_fix_by_id(fix_id)) modify->delete_fix(fix_id);
  delete[] fix_id;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(E);
    memory->destroy(nu);
    memory->destroy(cor);
    memory->destroy(mu);
    memory->destroy(mur);
    memory->destroy(etar);
    memory->destroy(rollmodel);
    memory->destroy(kn43);
    memory->destroy(kt8);
    memory->destroy(dampc);
    delete[] maxrad;
  }
  memory->destroy(new_np);
  memory->destroy(new_partner);
  memory->destroy(new_values);
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::allocate()
{
  allocated = 1;
  int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(E, n, n, "pair:E");
  memory->create(nu, n, n, "pair:nu");
  memory->create(cor, n, n, "pair:cor");
  memory->create(mu, n, n, "pair:mu");
  memory->create(mur, n, n, "pair:mur");
  memory->create(etar, n, n, "pair:etar");
  memory->create(rollmodel, n, n, "pair:rollmodel");
  memory->create(kn43, n, n, "pair:kn43");
  memory->create(kt8, n, n, "pair:kt8");
  memory->create(dampc, n, n, "pair:dampc");
  maxrad = new double[n];
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "tangential_damping") == 0) {
      if (iarg + 2 > narg) error->all(FLERR, "Illegal pair_style granular/paper command");
      tdamp_flag = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (strcmp(arg[iarg], "fncrit") == 0) {
      if (iarg + 2 > narg) error->all(FLERR, "Illegal pair_style granular/paper command");
      if (strcmp(arg[iarg + 1], "clip") == 0) fncrit_mode = FNCRIT_CLIP;
      else if (strcmp(arg[iarg + 1], "abs") == 0) fncrit_mode = FNCRIT_ABS;
      else error->all(FLERR, "pair_style granular/paper: fncrit must be clip or abs");
      iarg += 2;
    } else
      error->all(FLERR, "Unknown pair_style granular/paper keyword {}", arg[iarg]);
  }
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::derive(int i, int j)
{
  // identical materials: E* = E / (2 (1-nu^2)),  G* = E / (4 (2-nu)(1+nu))
  // (written in the same arithmetic form as LAMMPS' mix_stiffnessE/G)
  double Ei = E[i][j], pi = nu[i][j];
  double f1 = (1.0 - pi * pi) / Ei;
  double Estar = 1.0 / (f1 + f1);
  double g1 = 2.0 * (2.0 - pi) * (1.0 + pi) / Ei;
  double Gstar = 1.0 / (g1 + g1);
  kn43[i][j] = FOURTHIRDS * Estar;
  kt8[i][j] = 8.0 * Gstar;
  double logcor = log(cor[i][j]);
  // 2 sqrt(5/6) |beta| * sqrt(3/2): with S_n = 3/2 * Fne/delta this gives
  // gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*)
  double d = -ROOTTHREEBYTWO * TWOROOTFIVEBYSIX * logcor;
  d /= sqrt(MY_PI * MY_PI + logcor * logcor);
  dampc[i][j] = d;
}

void PairGranularPaper::coeff(int narg, char **arg)
{
  if (narg != 9)
    error->all(FLERR,
               "pair_coeff for granular/paper: I J E nu e mu mu_r eta_r none|cdt|epsd|epsd2");
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  double E_one = utils::numeric(FLERR, arg[2], false, lmp);
  double nu_one = utils::numeric(FLERR, arg[3], false, lmp);
  double e_one = utils::numeric(FLERR, arg[4], false, lmp);
  double mu_one = utils::numeric(FLERR, arg[5], false, lmp);
  double mur_one = utils::numeric(FLERR, arg[6], false, lmp);
  double etar_one = utils::numeric(FLERR, arg[7], false, lmp);
  int roll;
  if (strcmp(arg[8], "none") == 0) roll = ROLL_NONE;
  else if (strcmp(arg[8], "cdt") == 0) roll = ROLL_CDT;
  else if (strcmp(arg[8], "epsd") == 0) roll = ROLL_EPSD;
  else if (strcmp(arg[8], "epsd2") == 0) roll = ROLL_EPSD2;
  else error->all(FLERR, "Unknown granular/paper rolling model {}", arg[8]);

  if (E_one <= 0.0 || nu_one <= -1.0 || nu_one >= 0.5 || e_one <= 0.0 || e_one > 1.0 ||
      mu_one < 0.0 || mur_one < 0.0 || etar_one < 0.0)
    error->all(FLERR, "Illegal pair_coeff values for granular/paper");

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      E[i][j] = E_one;
      nu[i][j] = nu_one;
      cor[i][j] = e_one;
      mu[i][j] = mu_one;
      mur[i][j] = mur_one;
      etar[i][j] = etar_one;
      rollmodel[i][j] = roll;
      derive(i, j);
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair granular/paper requires atom attributes radius, rmass, omega, torque");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "Pair granular/paper requires ghost atoms store velocity (comm_modify vel yes)");
  if (force->newton_pair)
    error->all(FLERR, "Pair granular/paper requires newton pair off (per-atom history design)");

  neighbor->add_request(this, NeighConst::REQ_SIZE);

  // companion history fix
  Fix *f = modify->get_fix_by_id(fix_id);
  if (!f) f = modify->add_fix(std::string(fix_id) + " all GRANULAR/PAPER/HISTORY");
  if (strcmp(f->style, "GRANULAR/PAPER/HISTORY") != 0)
    error->all(FLERR, "Fix {} has unexpected style {}", fix_id, f->style);
  fix_history = static_cast<FixPaperHistory *>(f);

  // max radius per type (for cutoffs)
  int ntypes = atom->ntypes;
  double *local = new double[ntypes + 1];
  for (int t = 0; t <= ntypes; t++) local[t] = 0.0;
  double *radius = atom->radius;
  int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) local[type[i]] = MAX(local[type[i]], radius[i]);
  MPI_Allreduce(local, maxrad, ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  double gmax = 0.0;
  for (int t = 1; t <= ntypes; t++) gmax = MAX(gmax, maxrad[t]);
  for (int t = 1; t <= ntypes; t++)
    if (maxrad[t] == 0.0) maxrad[t] = gmax;
  delete[] local;
}

double PairGranularPaper::init_one(int i, int j)
{
  if (setflag[i][j] == 0)
    error->all(FLERR, "granular/paper: all pair coeffs must be set explicitly ({} {} missing)", i, j);
  E[j][i] = E[i][j];
  nu[j][i] = nu[i][j];
  cor[j][i] = cor[i][j];
  mu[j][i] = mu[i][j];
  mur[j][i] = mur[i][j];
  etar[j][i] = etar[i][j];
  rollmodel[j][i] = rollmodel[i][j];
  kn43[j][i] = kn43[i][j];
  kt8[j][i] = kt8[i][j];
  dampc[j][i] = dampc[i][j];
  return maxrad[i] + maxrad[j];
}

/* ----------------------------------------------------------------------
   contact kernel.  dx = x_i - x_j.  h[0..2] = tangential displacement xi,
   h[3..5] = EPSD rolling spring torque, both in i's perspective.
------------------------------------------------------------------------- */

void PairGranularPaper::contact(int i, int j, int itype, int jtype, const double *dx, double rsq,
                                double *h, int upd, Result &res)
{
  double **v = atom->v;
  double **omega = atom->omega;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  const double dt = update->dt;

  const double radi = radius[i], radj = radius[j];
  const double radsum = radi + radj;
  const double r = sqrt(rsq);
  const double rinv = 1.0 / r;
  const double delta = radsum - r;
  const double Reff = radi * radj / radsum;
  const double dR = delta * Reff;
  double nx[3];
  scale3(rinv, dx, nx);

  double vr[3], vn[3], vt[3], wr[3], tmp[3], vtr[3];
  sub3(v[i], v[j], vr);
  const double vnnr = dot3(vr, nx);
  scale3(vnnr, nx, vn);
  sub3(vr, vn, vt);
  wr[0] = radi * omega[i][0] + radj * omega[j][0];
  wr[1] = radi * omega[i][1] + radj * omega[j][1];
  wr[2] = radi * omega[i][2] + radj * omega[j][2];
  cross3(wr, nx, tmp);
  sub3(vt, tmp, vtr);

  const double meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
  const double a = sqrt(dR);    // contact radius sqrt(r* delta)

  // normal: Hertz + viscoelastic damping
  const double Fne = kn43[itype][jtype] * a * delta;
  const double damp_prefactor = dampc[itype][jtype] * sqrt(meff * Fne / delta);
  const double Fdamp = -damp_prefactor * vnnr;
  const double Fntot = Fne + Fdamp;
  double Fncrit = (fncrit_mode == FNCRIT_ABS) ? fabs(Fntot) : (Fntot > 0.0 ? Fntot : 0.0);

  // tangential: Mindlin spring (k_t = 8 G* a) with incremental history
  const double kt = kt8[itype][jtype] * a;
  const double Fscrit = mu[itype][jtype] * Fncrit;
  double *xi = h;
  if (upd) {
    double rsht = dot3(xi, nx);
    if (fabs(rsht) * kt > EPSILON * Fscrit) rotate_rescale_vec(xi, nx);
    scale3(dt, vtr, tmp);
    add3(xi, tmp, xi);
  }
  double fs[3];
  scale3(-kt, xi, fs);
  double magfs = len3(fs);
  if (Fscrit <= 0.0) {
    // zero Coulomb limit (mu = 0 or no compressive normal force): no tangential force
    fs[0] = fs[1] = fs[2] = 0.0;
    xi[0] = xi[1] = xi[2] = 0.0;
  } else if (magfs > Fscrit) {
    // sliding: rescale the spring to the Coulomb limit, no tangential damping
    if (len3(xi) != 0.0) {
      scale3(Fscrit / magfs, fs);
      scale3(-1.0 / kt, fs, xi);
    } else {
      fs[0] = fs[1] = fs[2] = 0.0;
    }
  } else if (tdamp_flag) {
    // sticking: add tangential damping 2 sqrt(5/6) |beta| sqrt(S_t m*) with S_t = k_t
    const double damp_t = dampc[itype][jtype] / ROOTTHREEBYTWO * sqrt(meff * kt);
    fs[0] -= damp_t * vtr[0];
    fs[1] -= damp_t * vtr[1];
    fs[2] -= damp_t * vtr[2];
  }

  // forces and torques (same lever-arm convention as LAMMPS pair granular)
  res.fn = Fntot;
  res.fs[0] = fs[0];
  res.fs[1] = fs[1];
  res.fs[2] = fs[2];
  scale3(Fntot, nx, res.fx);
  add3(res.fx, fs, res.fx);
  cross3(nx, fs, res.ti);
  scale3(-1.0, res.ti);
  res.tj[0] = res.ti[0];
  res.tj[1] = res.ti[1];
  res.tj[2] = res.ti[2];
  scale3(radi - 0.5 * delta, res.ti);
  scale3(radj - 0.5 * delta, res.tj);

  // rolling resistance
  const int roll = rollmodel[itype][jtype];
  double *Mk = h + 3;
  double M[3] = {0.0, 0.0, 0.0};
  if (roll != ROLL_NONE) {
    double relrot[3], wrel[3];
    sub3(omega[i], omega[j], relrot);
    scale3(dot3(relrot, nx), nx, tmp);
    sub3(relrot, tmp, wrel);    // projected on the tangent plane
    const double wmag = len3(wrel);
    const double Mmax = mur[itype][jtype] * Reff * Fncrit;
    if (roll == ROLL_CDT) {
      if (wmag * dt > 1e-15) scale3(-Mmax / wmag, wrel, M);
      Mk[0] = Mk[1] = Mk[2] = 0.0;
    } else {
      double kr;
      if (roll == ROLL_EPSD) {
        const double kn = kn43[itype][jtype] * a;    // = Fne/delta
        kr = 2.25 * kn * mur[itype][jtype] * mur[itype][jtype] * Reff * Reff;
      } else {
        kr = kt * Reff * Reff;
      }
      if (upd) {
        if (dot3(Mk, Mk) > 0.0) rotate_rescale_vec(Mk, nx);
        scale3(-kr * dt, wrel, tmp);
        add3(Mk, tmp, Mk);
      }
      const double mag = len3(Mk);
      if (mag > Mmax) {
        if (mag > 0.0) scale3(Mmax / mag, Mk);
      }
      // viscous rolling damping, applied always (f = 1)
      const double Ii = 1.4 * rmass[i] * radi * radi;    // I + m r^2, solid sphere
      const double Ij = 1.4 * rmass[j] * radj * radj;
      const double Ir = 1.0 / (1.0 / Ii + 1.0 / Ij);
      const double Cr = etar[itype][jtype] * 2.0 * sqrt(Ir * kr);
      M[0] = Mk[0] - Cr * wrel[0];
      M[1] = Mk[1] - Cr * wrel[1];
      M[2] = Mk[2] - Cr * wrel[2];
    }
    add3(res.ti, M, res.ti);
    sub3(res.tj, M, res.tj);
  } else {
    Mk[0] = Mk[1] = Mk[2] = 0.0;
  }
  svector[0] = Fntot;
  svector[1] = len3(fs);
  svector[2] = len3(M);
  svector[3] = delta;
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **f = atom->f;
  double **torque = atom->torque;
  double *radius = atom->radius;
  int *type = atom->type;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int upd = update->setupflag ? 0 : 1;

  if (nlocal > nmax_scratch) {
    nmax_scratch = atom->nmax;
    memory->destroy(new_np);
    memory->destroy(new_partner);
    memory->destroy(new_values);
    memory->create(new_np, nmax_scratch, "granular/paper:new_np");
    memory->create(new_partner, (bigint) nmax_scratch * MAXP, "granular/paper:new_partner");
    memory->create(new_values, (bigint) nmax_scratch * MAXP * NV, "granular/paper:new_values");
  }
  for (int i = 0; i < nlocal; i++) new_np[i] = 0;

  int *npartner = fix_history->npartner;
  tagint **partner = fix_history->partner;
  double **values = fix_history->values;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  double dx[3], h[NV];
  Result res;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int jtype = type[j];
      sub3(x[i], x[j], dx);
      const double rsq = dot3(dx, dx);
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum) continue;

      // fetch history (i's perspective)
      const tagint tj = tag[j];
      int k;
      for (k = 0; k < npartner[i]; k++)
        if (partner[i][k] == tj) break;
      if (k < npartner[i]) {
        for (int m = 0; m < NV; m++) h[m] = values[i][k * NV + m];
      } else {
        for (int m = 0; m < NV; m++) h[m] = 0.0;
      }

      contact(i, j, itype, jtype, dx, rsq, h, upd, res);

      // store new history: i keeps h, j (if owned) keeps -h
      if (new_np[i] >= MAXP) error->one(FLERR, "granular/paper: too many contacts for one atom");
      int n = new_np[i]++;
      new_partner[(bigint) i * MAXP + n] = tj;
      for (int m = 0; m < NV; m++) new_values[((bigint) i * MAXP + n) * NV + m] = h[m];
      if (j < nlocal) {
        if (new_np[j] >= MAXP) error->one(FLERR, "granular/paper: too many contacts for one atom");
        n = new_np[j]++;
        new_partner[(bigint) j * MAXP + n] = tag[i];
        for (int m = 0; m < NV; m++) new_values[((bigint) j * MAXP + n) * NV + m] = -h[m];
      }

      f[i][0] += res.fx[0];
      f[i][1] += res.fx[1];
      f[i][2] += res.fx[2];
      add3(torque[i], res.ti, torque[i]);
      if (j < nlocal) {
        f[j][0] -= res.fx[0];
        f[j][1] -= res.fx[1];
        f[j][2] -= res.fx[2];
        add3(torque[j], res.tj, torque[j]);
      }
      if (evflag)
        ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, res.fx[0], res.fx[1], res.fx[2], dx[0], dx[1], dx[2]);
    }
  }

  // commit: contacts not seen this step are dropped (history freed)
  for (int i = 0; i < nlocal; i++) {
    const int n = new_np[i];
    npartner[i] = n;
    if (n) {
      memcpy(partner[i], &new_partner[(bigint) i * MAXP], n * sizeof(tagint));
      memcpy(values[i], &new_values[(bigint) i * MAXP * NV], (size_t) n * NV * sizeof(double));
    }
  }
}

/* ---------------------------------------------------------------------- */

double PairGranularPaper::single(int i, int j, int itype, int jtype, double rsq,
                                 double /*factor_coul*/, double /*factor_lj*/, double &fforce)
{
  double *radius = atom->radius;
  double radsum = radius[i] + radius[j];
  for (int m = 0; m < single_extra; m++) svector[m] = 0.0;
  fforce = 0.0;
  if (rsq >= radsum * radsum) return 0.0;
  double h[NV] = {0, 0, 0, 0, 0, 0};
  if (fix_history && i < atom->nlocal) {
    tagint tj = atom->tag[j];
    for (int k = 0; k < fix_history->npartner[i]; k++)
      if (fix_history->partner[i][k] == tj) {
        for (int m = 0; m < NV; m++) h[m] = fix_history->values[i][k * NV + m];
        break;
      }
  }
  double dx[3];
  sub3(atom->x[i], atom->x[j], dx);
  Result res;
  contact(i, j, itype, jtype, dx, rsq, h, 0, res);
  fforce = res.fn / sqrt(rsq);
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void PairGranularPaper::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        double buf[6] = {E[i][j], nu[i][j], cor[i][j], mu[i][j], mur[i][j], etar[i][j]};
        fwrite(buf, sizeof(double), 6, fp);
        fwrite(&rollmodel[i][j], sizeof(int), 1, fp);
      }
    }
}

void PairGranularPaper::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        double buf[6];
        if (me == 0) {
          utils::sfread(FLERR, buf, sizeof(double), 6, fp, nullptr, error);
          utils::sfread(FLERR, &rollmodel[i][j], sizeof(int), 1, fp, nullptr, error);
        }
        MPI_Bcast(buf, 6, MPI_DOUBLE, 0, world);
        MPI_Bcast(&rollmodel[i][j], 1, MPI_INT, 0, world);
        E[i][j] = buf[0];
        nu[i][j] = buf[1];
        cor[i][j] = buf[2];
        mu[i][j] = buf[3];
        mur[i][j] = buf[4];
        etar[i][j] = buf[5];
        derive(i, j);
      }
    }
}

void PairGranularPaper::write_restart_settings(FILE *fp)
{
  fwrite(&tdamp_flag, sizeof(int), 1, fp);
  fwrite(&fncrit_mode, sizeof(int), 1, fp);
}

void PairGranularPaper::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &tdamp_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &fncrit_mode, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&tdamp_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&fncrit_mode, 1, MPI_INT, 0, world);
}

double PairGranularPaper::memory_usage()
{
  return (double) nmax_scratch * (sizeof(int) + MAXP * sizeof(tagint) + MAXP * NV * sizeof(double));
}
