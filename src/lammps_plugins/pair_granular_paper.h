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
  double **E, **nu, **cor, **mu, **mur, **etar;
  int **rollmodel;
  // derived
  double **kn43;      // 4/3 E*
  double **kt8;       // 8 G*
  double **dampc;     // -sqrt(3/2) 2 sqrt(5/6) ln(e)/sqrt(ln^2 e + pi^2)  ( = -2 sqrt(5/6) beta sqrt(3/2))

  int tdamp_flag;     // 1: tangential damping while sticking (default), 0: none
  int fncrit_mode;    // FNCRIT_CLIP (default) or FNCRIT_ABS
  double *maxrad;     // per type max radius (for cutoffs)
  int nmax_scratch;
  int *new_np;
  tagint *new_partner;
  double *new_values;

  FixPaperHistory *fix_history;
  char *fix_id;

  void allocate();
  void derive(int, int);
  struct Result {
    double fn, fs[3], fx[3], ti[3], tj[3];
  };
  // core contact kernel; h is the 6-value history from i's perspective (updated in place)
  void contact(int i, int j, int itype, int jtype, const double *dx, double rsq, double *h,
               int update_history, Result &res);
};

}    // namespace LAMMPS_NS

#endif
