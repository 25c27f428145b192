/* Per-atom contact-history storage for pair_style granular/paper.
   Each owned atom keeps a list of (partner tag, NVAL doubles), stored in the
   atom's OWN perspective.  All history quantities are antisymmetric under
   i<->j exchange, so the partner keeps the negated values. */
#ifndef SHEARCAL_FIX_PAPER_HISTORY_H
#define SHEARCAL_FIX_PAPER_HISTORY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixPaperHistory : public Fix {
 public:
  static constexpr int MAXPARTNER = 32;    // max simultaneous contacts per atom
  static constexpr int NVAL = 6;           // xi[3] (tangential), M[3] (rolling)

  FixPaperHistory(class LAMMPS *, int, char **);
  ~FixPaperHistory() override;
  int setmask() override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  // per-atom data, indexed by local atom index
  int *npartner;
  tagint **partner;    // [nmax][MAXPARTNER]
  double **values;     // [nmax][MAXPARTNER*NVAL]
  int nmax_alloc;
};

}    // namespace LAMMPS_NS

#endif
