/* pair_style granular/paper : Hertz-Mindlin + selectable rolling resistance
   (none | cdt | epsd | epsd2) for spheres.  Contact history is stored per atom
   by the companion FixPaperHistory (created internally).  See README.md. */
#ifndef SHEARCAL_PAIR_GRANULAR_PAPER_H
#define SHEARCAL_PAIR_GRANULAR_PAPER_H

#include "pair.h"

namespace LAMMPS_NS {

class FixPaperHistory;

class PairGranularPaper : public Pair {
 public:
  enum { ROLL_NONE = 0, ROLL_CDT = 1, ROLL_EPSD = 2, ROLL_EPSD2 = 3 };
  enum { FNCRIT_CLIP = 0, FNCRIT_ABS = 1 };

  PairGranularPaper(class LAMMPS *);
  ~PairGranularPaper() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double single(int, int, int, int, double, double, double, double &) override;
  double memory_usage() override;

 protected:
  // per type-pair input coefficients
  double **E, **nu, **cor, **mu, **mur, **etar, **krf;
  int **rollmodel;
  // derived
  double **kn43;      // 4/3 E*
  double **kt8;       // 8 G*
  double **dampc;     // -sqrt(3/2) 2 sqrt(5/6) ln(e)/sqrt(ln^2 e + pi^2)  ( = -2 sqrt(5/6) beta sqrt(3/2))

  int tdamp_flag;     // 1: tangential damping while sticking (default), 0: none
  int fncrit_mode;    // FNCRIT_CLIP (default) or FNCRIT_ABS
  int restart_version = 0;    // format of the restart being read (see write_restart_settings)
  double *maxrad;     // per type max radius (for cutoffs)

 public:
  // per type-pair constants for the kernel, filled in init_one / derive
  struct Coef {
    double kn43;     // 4/3 E*                      (F_n,el = kn43 a delta)
    double kt8;      // 8 G*                        (k_t = kt8 a)
    double dampn;    // dampc sqrt(kn43)            (gamma_n = dampn sqrt(m* a))
    double dampt;    // dampc/sqrt(3/2) sqrt(kt8)   (gamma_t = dampt sqrt(m* a))
    double mu;       // sliding friction
    double mur;      // rolling friction
    double krc;      // EPSD: k_r = krc a r*^2, krc = 2.25 kn43 mu_r^2;  EPSD2: kt8
    double etar2;    // 2 eta_r
    double krf;      // rolling stiffness factor (kr_factor; 1 = the paper's law)
    int roll;        // rolling model
    int pad;
  };
  Coef *coef;         // [(ntypes+1)*(ntypes+1)]
  int roll_uniform;   // rolling model shared by all type pairs, -1 if mixed
  int use_avx;        // run the AVX build of the kernel (runtime CPU check)
  int coef_uniform;   // all type pairs have the same Coef (kernel vectorized across contacts)

 protected:

  FixPaperHistory *fix_history;
  char *fix_id;

  void allocate();
  void derive(int, int);
  // ROLL: rolling model of every type pair (ROLL_*), or -1 = per type pair
  template <int ROLL, int UPD, int EVFLAG> inline __attribute__((always_inline)) void eval();
  template <int ROLL, int UPD, int EVFLAG> void eval_sse();
  template <int ROLL, int UPD, int EVFLAG> void eval_avx();
  template <int ROLL> void dispatch(int upd, int ev);
};

}    // namespace LAMMPS_NS

#endif
