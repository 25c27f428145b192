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
#include <cstdint>
#include <cstdlib>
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

}    // namespace

/* ---------------------------------------------------------------------- */

PairGranularPaper::PairGranularPaper(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  single_extra = 7;  // fn, |F_t|, |M_r|, delta, and the force on i (fx, fy, fz)
  svector = new double[single_extra];
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  restartinfo = 1;
  centroidstressflag = CENTROID_NOTAVAIL;

  E = nu = cor = mu = mur = etar = krf = nullptr;
  rollmodel = nullptr;
  kn43 = kt8 = dampc = nullptr;
  maxrad = nullptr;
  tdamp_flag = 1;
  fncrit_mode = FNCRIT_CLIP;
  coef = nullptr;
  roll_uniform = ROLL_NONE;
  coef_uniform = 0;
  // the kernel is also compiled for AVX (3-operand VEX encoding, no FMA, so the
  // results are bitwise those of the SSE build); picked at run time.
  // SHEARCAL_GRANPAPER_NOAVX=1 forces the generic x86-64-v2 build.
  __builtin_cpu_init();
  use_avx = __builtin_cpu_supports("avx") ? 1 : 0;
  const char *noavx = getenv("SHEARCAL_GRANPAPER_NOAVX");
  if (noavx && noavx[0] && strcmp(noavx, "0") != 0) use_avx = 0;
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
    memory->destroy(krf);
    memory->destroy(rollmodel);
    memory->destroy(kn43);
    memory->destroy(kt8);
    memory->destroy(dampc);
    delete[] maxrad;
  }
  delete[] coef;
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
  memory->create(krf, n, n, "pair:krf");
  memory->create(rollmodel, n, n, "pair:rollmodel");
  memory->create(kn43, n, n, "pair:kn43");
  memory->create(kt8, n, n, "pair:kt8");
  memory->create(dampc, n, n, "pair:dampc");
  maxrad = new double[n];
  coef = new Coef[n * n]();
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
  // optional trailing "kr_factor f": rolling stiffness (EPSD, EPSD2) scaled by f, for the
  // rolling-stiffness sensitivity knob; f = 1 is the paper's law
  if (narg != 9 && narg != 11)
    error->all(FLERR,
               "pair_coeff for granular/paper: I J E nu e mu mu_r eta_r none|cdt|epsd|epsd2 [kr_factor f]");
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
  double krf_one = 1.0;
  if (narg == 11) {
    if (strcmp(arg[9], "kr_factor") != 0)
      error->all(FLERR, "Unknown granular/paper pair_coeff keyword {}", arg[9]);
    krf_one = utils::numeric(FLERR, arg[10], false, lmp);
    if (krf_one <= 0.0) error->all(FLERR, "granular/paper kr_factor must be > 0");
  }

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
      krf[i][j] = krf_one;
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
  roll_uniform = -2;    // set by init_one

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
  krf[j][i] = krf[i][j];
  rollmodel[j][i] = rollmodel[i][j];
  kn43[j][i] = kn43[i][j];
  kt8[j][i] = kt8[i][j];
  dampc[j][i] = dampc[i][j];

  // kernel constants (same for i-j and j-i)
  Coef c;
  c.kn43 = kn43[i][j];
  c.kt8 = kt8[i][j];
  c.dampn = dampc[i][j] * sqrt(kn43[i][j]);
  c.dampt = dampc[i][j] / ROOTTHREEBYTWO * sqrt(kt8[i][j]);
  c.mu = mu[i][j];
  c.mur = mur[i][j];
  c.krc = 2.25 * kn43[i][j] * mur[i][j] * mur[i][j] * krf[i][j];
  c.krf = krf[i][j];
  c.etar2 = etar[i][j] * 2.0;
  c.roll = rollmodel[i][j];
  c.pad = 0;
  const int n = atom->ntypes + 1;
  coef[i * n + j] = c;
  coef[j * n + i] = c;
  if (roll_uniform == -2) roll_uniform = c.roll;
  else if (roll_uniform != c.roll) roll_uniform = -1;
  return maxrad[i] + maxrad[j];
}

/* ----------------------------------------------------------------------
   contact kernel (one touching pair).  (dx,dy,dz) = x_i - x_j.
   h[0..2] = tangential displacement xi, h[3..5] = EPSD rolling spring torque,
   both in i's perspective, updated in place.
   ROLL = ROLL_NONE/CDT/EPSD/EPSD2: every type pair uses that model,
   ROLL = -1: the rolling model of the type pair is selected at run time.
   UPD = 0 at setup: histories are not incremented.
------------------------------------------------------------------------- */

namespace {
struct KOut {
  double fx, fy, fz;       // force on i
  double tix, tiy, tiz;    // torque on i
  double tjx, tjy, tjz;    // torque on j
  double fn, fs2, M2, delta;
};

template <int ROLL, int UPD>
inline __attribute__((always_inline)) void
kernel(const PairGranularPaper::Coef &c, const int tdamp, const double fnsign, const double dt,
       const double dx, const double dy, const double dz, const double rsq, const double radi,
       const double radj, const double mi, const double mj, const double *vi, const double *vj,
       const double *wi, const double *wj, double *__restrict h, KOut &o)
{
  const double radsum = radi + radj;
  const double r = sqrt(rsq);
  const double rinv = 1.0 / r;
  const double delta = radsum - r;
  const double Reff = radi * radj / radsum;
  const double meff = mi * mj / (mi + mj);
  const double nx = dx * rinv, ny = dy * rinv, nz = dz * rinv;

  // relative velocity, its normal part, tangential part incl. rotation
  const double vrx = vi[0] - vj[0], vry = vi[1] - vj[1], vrz = vi[2] - vj[2];
  const double vnnr = vrx * nx + vry * ny + vrz * nz;
  const double wrx = radi * wi[0] + radj * wj[0];
  const double wry = radi * wi[1] + radj * wj[1];
  const double wrz = radi * wi[2] + radj * wj[2];
  const double vtrx = (vrx - vnnr * nx) - (wry * nz - wrz * ny);
  const double vtry = (vry - vnnr * ny) - (wrz * nx - wrx * nz);
  const double vtrz = (vrz - vnnr * nz) - (wrx * ny - wry * nx);

  // normal: Hertz + viscoelastic damping; a = sqrt(r* delta), S_n m* ~ m* a
  const double a = sqrt(delta * Reff);
  const double sma = sqrt(meff * a);
  const double Fne = c.kn43 * a * delta;
  const double Fntot = Fne - c.dampn * sma * vnnr;
  // fncrit abs: max(F, -F) = |F|;  clip: max(F, +0) (fnsign = -1 or 0; "+ 0.0" turns -0 into +0)
  const double sF = fnsign * Fntot + 0.0;
  const double Fncrit = (Fntot > sF) ? Fntot : sF;

  // tangential: Mindlin spring (k_t = 8 G* a), incremental history
  const double kt = c.kt8 * a;
  const double Fscrit = c.mu * Fncrit;
  double xx = h[0], xy = h[1], xz = h[2];
  if (UPD) {
    const double rsht = xx * nx + xy * ny + xz * nz;
    if (fabs(rsht) * kt > EPSILON * Fscrit) {
      // rotate onto the tangent plane, keep the magnitude
      const double shr2 = xx * xx + xy * xy + xz * xz;
      xx -= rsht * nx;
      xy -= rsht * ny;
      xz -= rsht * nz;
      const double prj2 = xx * xx + xy * xy + xz * xz;
      const double s = (prj2 > 0.0) ? sqrt(shr2 / prj2) : 0.0;
      xx *= s;
      xy *= s;
      xz *= s;
    }
    xx += dt * vtrx;
    xy += dt * vtry;
    xz += dt * vtrz;
  }
  double fsx = -kt * xx, fsy = -kt * xy, fsz = -kt * xz;
  const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
  if (Fscrit <= 0.0) {
    // zero Coulomb limit (mu = 0 or no compressive normal force): no tangential force
    fsx = fsy = fsz = 0.0;
    xx = xy = xz = 0.0;
  } else if (fs2 > Fscrit * Fscrit) {
    // sliding: rescale the spring to the Coulomb limit, no tangential damping
    // (fs2 > 0 here, so xi != 0)
    const double s = Fscrit / sqrt(fs2);
    fsx *= s;
    fsy *= s;
    fsz *= s;
    const double mkinv = -1.0 / kt;
    xx = mkinv * fsx;
    xy = mkinv * fsy;
    xz = mkinv * fsz;
  } else if (tdamp) {
    // sticking: tangential damping 2 sqrt(5/6) |beta| sqrt(k_t m*)
    const double damp_t = c.dampt * sma;
    fsx -= damp_t * vtrx;
    fsy -= damp_t * vtry;
    fsz -= damp_t * vtrz;
  }
  // at setup (UPD = 0) the stored history stays as the last step left it: the Coulomb and
  // rolling limits above use the setup's normal force, which is not that step's (the box and
  // the ghosts have moved since), and a run resumed from a restart file would otherwise start
  // from other springs than the uninterrupted run
  if (UPD) {
    h[0] = xx;
    h[1] = xy;
    h[2] = xz;
  }

  // forces and torques (same lever-arm convention as LAMMPS pair granular)
  o.fx = Fntot * nx + fsx;
  o.fy = Fntot * ny + fsy;
  o.fz = Fntot * nz + fsz;
  const double tx = -(ny * fsz - nz * fsy);
  const double ty = -(nz * fsx - nx * fsz);
  const double tz = -(nx * fsy - ny * fsx);
  const double li = radi - 0.5 * delta, lj = radj - 0.5 * delta;
  o.tix = tx * li;
  o.tiy = ty * li;
  o.tiz = tz * li;
  o.tjx = tx * lj;
  o.tjy = ty * lj;
  o.tjz = tz * lj;
  o.fn = Fntot;
  o.fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
  o.M2 = 0.0;
  o.delta = delta;

  // rolling resistance
  const int roll = (ROLL >= 0) ? ROLL : c.roll;
  if (roll != PairGranularPaper::ROLL_NONE) {
    const double rrx = wi[0] - wj[0], rry = wi[1] - wj[1], rrz = wi[2] - wj[2];
    const double rrn = rrx * nx + rry * ny + rrz * nz;
    const double wlx = rrx - rrn * nx, wly = rry - rrn * ny, wlz = rrz - rrn * nz;
    const double Mmax = c.mur * Reff * Fncrit;
    double Mx = 0.0, My = 0.0, Mz = 0.0;
    if (roll == PairGranularPaper::ROLL_CDT) {
      const double wmag = sqrt(wlx * wlx + wly * wly + wlz * wlz);
      if (wmag * dt > 1e-15) {
        const double s = -Mmax / wmag;
        Mx = s * wlx;
        My = s * wly;
        Mz = s * wlz;
      }
      if (UPD) h[3] = h[4] = h[5] = 0.0;
    } else {
      const double kr = (roll == PairGranularPaper::ROLL_EPSD) ? c.krc * a * Reff * Reff
                                                                 : c.krf * kt * Reff * Reff;
      double mx = h[3], my = h[4], mz = h[5];
      if (UPD) {
        const double m2 = mx * mx + my * my + mz * mz;
        if (m2 > 0.0) {
          const double rsht = mx * nx + my * ny + mz * nz;
          mx -= rsht * nx;
          my -= rsht * ny;
          mz -= rsht * nz;
          const double prj2 = mx * mx + my * my + mz * mz;
          const double s = (prj2 > 0.0) ? sqrt(m2 / prj2) : 0.0;
          mx *= s;
          my *= s;
          mz *= s;
        }
        const double kdt = -kr * dt;
        mx += kdt * wlx;
        my += kdt * wly;
        mz += kdt * wlz;
      }
      const double mag2 = mx * mx + my * my + mz * mz;
      if (mag2 > Mmax * Mmax) {
        const double s = Mmax / sqrt(mag2);
        mx *= s;
        my *= s;
        mz *= s;
      }
      if (UPD) {
        h[3] = mx;
        h[4] = my;
        h[5] = mz;
      }
      // viscous rolling damping, applied always (f = 1); I + m r^2 = 1.4 m r^2
      const double Ii = 1.4 * mi * radi * radi;
      const double Ij = 1.4 * mj * radj * radj;
      const double Ir = Ii * Ij / (Ii + Ij);
      const double Cr = c.etar2 * sqrt(Ir * kr);
      Mx = mx - Cr * wlx;
      My = my - Cr * wly;
      Mz = mz - Cr * wlz;
    }
    o.tix += Mx;
    o.tiy += My;
    o.tiz += Mz;
    o.tjx -= Mx;
    o.tjy -= My;
    o.tjz -= Mz;
    o.M2 = Mx * Mx + My * My + Mz * Mz;
  } else {
    h[3] = h[4] = h[5] = 0.0;
  }
}

typedef double dbl3[3];

constexpr int KB = 64;    // neighbor entries per block (SoA buffers stay in L1)
struct SoaBlock {
  alignas(32) double dx[KB], dy[KB], dz[KB], rsq[KB], ri[KB], rj[KB], mi[KB], mj[KB];
  alignas(32) double vi[3][KB], vj[3][KB], wi[3][KB], wj[3][KB];
  alignas(32) double h[NV][KB];    // history in / out
  alignas(32) double o[9][KB];     // f, torque_i, torque_j
};

// the contact kernel over the contacts of a block, one coefficient set
template <int ROLL, int UPD>
inline __attribute__((always_inline)) void soa_block(const PairGranularPaper::Coef &c,
                                                     const int tdamp, const double fnsign,
                                                     const double dt, const int n,
                                                     SoaBlock &__restrict B)
{
#pragma GCC ivdep
  for (int m = 0; m < n; m++) {
    const double vi[3] = {B.vi[0][m], B.vi[1][m], B.vi[2][m]};
    const double vj[3] = {B.vj[0][m], B.vj[1][m], B.vj[2][m]};
    const double wi[3] = {B.wi[0][m], B.wi[1][m], B.wi[2][m]};
    const double wj[3] = {B.wj[0][m], B.wj[1][m], B.wj[2][m]};
    double h[NV];
    for (int q = 0; q < NV; q++) h[q] = B.h[q][m];
    KOut o;
    kernel<ROLL, UPD>(c, tdamp, fnsign, dt, B.dx[m], B.dy[m], B.dz[m], B.rsq[m], B.ri[m],
                      B.rj[m], B.mi[m], B.mj[m], vi, vj, wi, wj, h, o);
    for (int q = 0; q < NV; q++) B.h[q][m] = h[q];
    B.o[0][m] = o.fx;
    B.o[1][m] = o.fy;
    B.o[2][m] = o.fz;
    B.o[3][m] = o.tix;
    B.o[4][m] = o.tiy;
    B.o[5][m] = o.tiz;
    B.o[6][m] = o.tjx;
    B.o[7][m] = o.tjy;
    B.o[8][m] = o.tjz;
  }
}

// bits of a AND m (m = 0: +0.0, m = ~0: a), without a branch
inline __attribute__((always_inline)) double andmask(double a, uint64_t m)
{
  uint64_t b;
  memcpy(&b, &a, sizeof b);
  b &= m;
  memcpy(&a, &b, sizeof a);
  return a;
}
}    // namespace

/* ---------------------------------------------------------------------- */

/* The neighbor entries (k = 0 .. total-1, ilist order) are processed as one flat list, in
   blocks of KB entries, with two passes per block:
   1. branch-free contact test for every entry: the touching entries are written to a
      compact list (the touching test is data-dependent and ~50 % taken in a dense
      packing, so as a branch it is mispredicted about every second pair);
   2. the contact kernel for the touching entries only, in the same order, without a
      per-atom inner loop (whose data-dependent exit is mispredicted once per atom).
      With one coefficient set for all type pairs, the kernel runs on SoA buffers as a
      loop vectorized across contacts (see soa_block), else contact by contact.
   The per-atom sums of i's own contacts are kept in registers and added to f[i] /
   torque[i] when the owner changes, as in a per-atom loop: the additions happen in
   exactly the same order, so the results are bitwise those of the nested loop.
   The owner switch and j < nlocal are handled with selects (flush / ghost updates
   go to a local sink), not branches. */
template <int ROLL, int UPD, int EVFLAG>
inline __attribute__((always_inline)) void PairGranularPaper::eval()
{
  const dbl3 *__restrict x = (const dbl3 *) atom->x[0];
  const dbl3 *__restrict v = (const dbl3 *) atom->v[0];
  const dbl3 *__restrict omega = (const dbl3 *) atom->omega[0];
  double *const f0 = atom->f[0];
  double *const t0 = atom->torque[0];
  const double *__restrict radius = atom->radius;
  const double *__restrict rmass = atom->rmass;
  const int *__restrict type = atom->type;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const int tdamp = tdamp_flag;
  const double fnsign = (fncrit_mode == FNCRIT_ABS) ? -1.0 : 0.0;
  const int ntp1 = atom->ntypes + 1;

  double *__restrict hist = fix_history->nbr_hist;
  unsigned char *__restrict touch = fix_history->nbr_touch;
  const int *__restrict pi = fix_history->nbr_i;
  const int *__restrict pj = fix_history->nbr_j;
  const int total = (int) fix_history->nbr_off[list->inum];

  // Global virial summed here, not through ev_tally_xyz (a call per contact, ~10% of Pair):
  // the same products and additions in the same order (ev_tally_xyz with newton off adds
  // 0.5 v for an owned i, then 0.5 v for an owned j), so the sum is bitwise that of
  // ev_tally_xyz. Per-atom tallies (compute stress/atom etc.) still go through it.
  const bool vglobal_only = EVFLAG && vflag_global && !vflag_atom && !cvflag_atom && !eflag_atom;
  double vsum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  auto tally = [&](int i, int j, double fx, double fy, double fz, double dx, double dy, double dz)
      __attribute__((always_inline)) {
    if (!vglobal_only) {
      ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, fx, fy, fz, dx, dy, dz);
      return;
    }
    const double h[6] = {0.5 * (dx * fx), 0.5 * (dy * fy), 0.5 * (dz * fz),
                         0.5 * (dx * fy), 0.5 * (dx * fz), 0.5 * (dy * fz)};
    const uint64_t mi = (uint64_t) 0 - (uint64_t) (i < nlocal);
    const uint64_t mj = (uint64_t) 0 - (uint64_t) (j < nlocal);
    for (int n = 0; n < 6; n++) vsum[n] += andmask(h[n], mi);
    for (int n = 0; n < 6; n++) vsum[n] += andmask(h[n], mj);
  };

  double sink[3] = {0.0, 0.0, 0.0};
  double *fcur = sink, *tcur = sink;
  int cur = -1;
  double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
  const uintptr_t usink = (uintptr_t) sink;

  // One contact's force and torques: onto i into the register sums (flushed to f[i], torque[i]
  // when the owner changes), onto j directly (owned j only; ghosts go to the sink). Shared by
  // the SoA and the per-contact paths, so that both add in the same order.
  auto scatter = [&](int i, int j, double fx, double fy, double fz, double tix, double tiy, double tiz,
                     double tjx, double tjy, double tjz) __attribute__((always_inline)) {
    // new owner: add the previous owner's sums (to the sink if it is the same owner)
    const bool ng = (i != cur);
    cur = i;
    double *ff = ng ? fcur : sink;
    double *tf = ng ? tcur : sink;
    ff[0] += fxi;
    ff[1] += fyi;
    ff[2] += fzi;
    tf[0] += txi;
    tf[1] += tyi;
    tf[2] += tzi;
    fcur = f0 + 3 * (bigint) i;
    tcur = t0 + 3 * (bigint) i;
    // restart the sums from +0.0 for a new owner: AND with an all-zero/all-one mask
    // (a ?: on doubles is compiled to a branch, which is what this loop avoids)
    const uint64_t keep = (uint64_t) 0 - (uint64_t) (!ng);
    fxi = andmask(fxi, keep) + fx;
    fyi = andmask(fyi, keep) + fy;
    fzi = andmask(fzi, keep) + fz;
    txi = andmask(txi, keep) + tix;
    tyi = andmask(tyi, keep) + tiy;
    tzi = andmask(tzi, keep) + tiz;
    // j side, pointer chosen with a mask
    const uintptr_t jm = (uintptr_t) 0 - (uintptr_t) (j < nlocal);
    double *fj = (double *) ((((uintptr_t) (f0 + 3 * (bigint) j)) & jm) | (usink & ~jm));
    double *tj = (double *) ((((uintptr_t) (t0 + 3 * (bigint) j)) & jm) | (usink & ~jm));
    fj[0] -= fx;
    fj[1] -= fy;
    fj[2] -= fz;
    tj[0] += tjx;
    tj[1] += tjy;
    tj[2] += tjz;
  };

  // the entries are processed in blocks, so that pass 2 finds x, radius of the block's
  // atoms still in L1 (the owner sums carry over from one block to the next)
  int tl[KB];
  SoaBlock B;
  const bool cu = coef_uniform;
  const Coef c0 = coef[ntp1 + 1];
  for (int kb = 0; kb < total; kb += KB) {
    const int ke = (total - kb < KB) ? total : kb + KB;

    // pass 1: contact test, history of broken contacts cleared, touching entries listed
    int nt = 0;
    for (int k = kb; k < ke; k++) {
      const int i = pi[k];
      const int j = pj[k];
      const double dx = x[i][0] - x[j][0];
      const double dy = x[i][1] - x[j][1];
      const double dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radius[i] + radius[j];
      const int t = !(rsq >= radsum * radsum);    // (NaN counts as touching, as before)
      const int old = touch[k];
      touch[k] = (unsigned char) t;
      if (old > t) {
        // the contact is broken: its history is cleared (rare)
        double *h = hist + (bigint) k * NV;
        h[0] = h[1] = h[2] = h[3] = h[4] = h[5] = 0.0;
      }
      tl[nt] = k;
      nt += t;
    }

    if (cu) {
      // pass 2, uniform coefficients: gather the block's contacts into SoA buffers, run the
      // kernel as a loop the compiler vectorizes across contacts (2 or 4 lanes, the same
      // IEEE operations per lane, so bitwise the scalar results; the divide/sqrt unit is
      // the bottleneck of the kernel and packed divides/sqrts cost about the same as
      // scalar ones), then write back in the original order.
      for (int m = 0; m < nt; m++) {
        const int k = tl[m];
        const int i = pi[k];
        const int j = pj[k];
        const double dx = x[i][0] - x[j][0];
        const double dy = x[i][1] - x[j][1];
        const double dz = x[i][2] - x[j][2];
        B.dx[m] = dx;
        B.dy[m] = dy;
        B.dz[m] = dz;
        B.rsq[m] = dx * dx + dy * dy + dz * dz;
        B.ri[m] = radius[i];
        B.rj[m] = radius[j];
        B.mi[m] = rmass[i];
        B.mj[m] = rmass[j];
        B.vi[0][m] = v[i][0];
        B.vi[1][m] = v[i][1];
        B.vi[2][m] = v[i][2];
        B.vj[0][m] = v[j][0];
        B.vj[1][m] = v[j][1];
        B.vj[2][m] = v[j][2];
        B.wi[0][m] = omega[i][0];
        B.wi[1][m] = omega[i][1];
        B.wi[2][m] = omega[i][2];
        B.wj[0][m] = omega[j][0];
        B.wj[1][m] = omega[j][1];
        B.wj[2][m] = omega[j][2];
        const double *h = hist + (bigint) k * NV;
        for (int q = 0; q < NV; q++) B.h[q][m] = h[q];
      }
      soa_block<ROLL, UPD>(c0, tdamp, fnsign, dt, nt, B);
      for (int m = 0; m < nt; m++) {
        const int k = tl[m];
        const int i = pi[k];
        const int j = pj[k];
        double *h = hist + (bigint) k * NV;
        for (int q = 0; q < NV; q++) h[q] = B.h[q][m];
      scatter(i, j, B.o[0][m], B.o[1][m], B.o[2][m], B.o[3][m], B.o[4][m], B.o[5][m], B.o[6][m], B.o[7][m],
              B.o[8][m]);
        if (EVFLAG) tally(i, j, B.o[0][m], B.o[1][m], B.o[2][m], B.dx[m], B.dy[m], B.dz[m]);
      }
      continue;
    }

    // pass 2: touching entries of the block
    for (int m = 0; m < nt; m++) {
      const int k = tl[m];
      const int i = pi[k];
      const int j = pj[k];
      const double xi0 = x[i][0], xi1 = x[i][1], xi2 = x[i][2];
      const double dx = xi0 - x[j][0];
      const double dy = xi1 - x[j][1];
      const double dz = xi2 - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radi = radius[i];
      const double radj = radius[j];

      KOut o;
      kernel<ROLL, UPD>(coef[type[i] * ntp1 + type[j]], tdamp, fnsign, dt, dx, dy, dz, rsq, radi,
                        radj, rmass[i], rmass[j], v[i], v[j], omega[i], omega[j],
                        hist + (bigint) k * NV, o);

      scatter(i, j, o.fx, o.fy, o.fz, o.tix, o.tiy, o.tiz, o.tjx, o.tjy, o.tjz);
      if (EVFLAG) tally(i, j, o.fx, o.fy, o.fz, dx, dy, dz);
    }
  }
  fcur[0] += fxi;
  fcur[1] += fyi;
  fcur[2] += fzi;
  tcur[0] += txi;
  tcur[1] += tyi;
  tcur[2] += tzi;
  // virial[] is zeroed by ev_init and only this loop adds to it: 0.0 + s is s
  if (vglobal_only)
    for (int n = 0; n < 6; n++) virial[n] += vsum[n];
}

template <int ROLL, int UPD, int EVFLAG> __attribute__((noinline)) void PairGranularPaper::eval_sse()
{
  eval<ROLL, UPD, EVFLAG>();
}

template <int ROLL, int UPD, int EVFLAG>
__attribute__((noinline, target("avx"))) void PairGranularPaper::eval_avx()
{
  eval<ROLL, UPD, EVFLAG>();
}

template <int ROLL> void PairGranularPaper::dispatch(int upd, int ev)
{
  if (use_avx) {
    if (upd) {
      if (ev) eval_avx<ROLL, 1, 1>();
      else eval_avx<ROLL, 1, 0>();
    } else {
      if (ev) eval_avx<ROLL, 0, 1>();
      else eval_avx<ROLL, 0, 0>();
    }
  } else {
    if (upd) {
      if (ev) eval_sse<ROLL, 1, 1>();
      else eval_sse<ROLL, 1, 0>();
    } else {
      if (ev) eval_sse<ROLL, 0, 1>();
      else eval_sse<ROLL, 0, 0>();
    }
  }
}

void PairGranularPaper::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // per-neighbor history matching the current list (rebuilt only after reneighboring)
  fix_history->prepare_neighbor_storage(list);
  const int upd = update->setupflag ? 0 : 1;

  // one coefficient set for all type pairs? (then the kernel runs on SoA blocks)
  {
    const int n = atom->ntypes + 1;
    const Coef &c0 = coef[n + 1];
    coef_uniform = (roll_uniform >= 0) ? 1 : 0;
    for (int i = 1; i < n && coef_uniform; i++)
      for (int j = 1; j < n; j++)
        if (memcmp(&coef[i * n + j], &c0, sizeof(Coef)) != 0) {
          coef_uniform = 0;
          break;
        }
  }

  switch (roll_uniform) {
    case ROLL_NONE: dispatch<ROLL_NONE>(upd, evflag); break;
    case ROLL_CDT: dispatch<ROLL_CDT>(upd, evflag); break;
    case ROLL_EPSD: dispatch<ROLL_EPSD>(upd, evflag); break;
    case ROLL_EPSD2: dispatch<ROLL_EPSD2>(upd, evflag); break;
    default: dispatch<-1>(upd, evflag); break;
  }
  fix_history->mark_modified();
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
    fix_history->sync_to_atoms();
    tagint tj = atom->tag[j];
    for (int k = 0; k < fix_history->npartner[i]; k++)
      if (fix_history->partner[i][k] == tj) {
        for (int m = 0; m < NV; m++) h[m] = fix_history->values[i][k * NV + m];
        break;
      }
  }
  double **x = atom->x;
  const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
  KOut o;
  kernel<-1, 0>(coef[itype * (atom->ntypes + 1) + jtype], tdamp_flag, (fncrit_mode == FNCRIT_ABS) ? -1.0 : 0.0,
               update->dt, dx, dy, dz, rsq, radius[i], radius[j], atom->rmass[i], atom->rmass[j],
               atom->v[i], atom->v[j], atom->omega[i], atom->omega[j], h, o);
  svector[0] = o.fn;
  svector[1] = sqrt(o.fs2);
  svector[2] = sqrt(o.M2);
  svector[3] = o.delta;
  svector[4] = o.fx;
  svector[5] = o.fy;
  svector[6] = o.fz;
  fforce = o.fn / sqrt(rsq);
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
        double buf[7] = {E[i][j], nu[i][j], cor[i][j], mu[i][j], mur[i][j], etar[i][j], krf[i][j]};
        fwrite(buf, sizeof(double), 7, fp);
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
        const int nbuf = restart_version >= 1 ? 7 : 6;
        double buf[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0};
        if (me == 0) {
          utils::sfread(FLERR, buf, sizeof(double), nbuf, fp, nullptr, error);
          utils::sfread(FLERR, &rollmodel[i][j], sizeof(int), 1, fp, nullptr, error);
        }
        MPI_Bcast(buf, 7, MPI_DOUBLE, 0, world);
        MPI_Bcast(&rollmodel[i][j], 1, MPI_INT, 0, world);
        E[i][j] = buf[0];
        nu[i][j] = buf[1];
        cor[i][j] = buf[2];
        mu[i][j] = buf[3];
        mur[i][j] = buf[4];
        etar[i][j] = buf[5];
        krf[i][j] = buf[6];
        derive(i, j);
      }
    }
}

// The restart format version rides in the upper bits of tdamp_flag (0 or 1), so that files
// written before kr_factor existed (version 0: 6 doubles per pair) still read.
static constexpr int RESTART_VERSION = 1;

void PairGranularPaper::write_restart_settings(FILE *fp)
{
  const int tagged = tdamp_flag | (RESTART_VERSION << 4);
  fwrite(&tagged, sizeof(int), 1, fp);
  fwrite(&fncrit_mode, sizeof(int), 1, fp);
}

void PairGranularPaper::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &tdamp_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &fncrit_mode, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&tdamp_flag, 1, MPI_INT, 0, world);
  restart_version = tdamp_flag >> 4;
  tdamp_flag &= 15;
  MPI_Bcast(&fncrit_mode, 1, MPI_INT, 0, world);
}

double PairGranularPaper::memory_usage()
{
  return 0.0;    // the contact history is accounted for by the history fix
}
