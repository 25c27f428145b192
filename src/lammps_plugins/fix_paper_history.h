/* Contact-history storage for pair_style granular/paper.

   Two representations of the same data:

   * per neighbor-list entry (the working copy used by the pair every step):
     nbr_hist[k*NVAL..] and nbr_touch[k] for the k-th entry of the pair's half
     neighbor list (entries counted in ilist order).  Valid as long as the
     neighbor list is not rebuilt and atoms are not reordered.  Lookup is O(1).

   * per atom (the persistent copy used for atom sorting, migration between
     ranks, restart files and single()): each owned atom keeps a list of
     (partner tag, NVAL doubles), stored in the atom's OWN perspective.  All
     history quantities are antisymmetric under i<->j exchange, so the partner
     keeps the negated values.

   The per-atom copy is refreshed from the per-neighbor copy only when needed:
   before atoms are exchanged/sorted (pre_exchange, setup_pre_exchange,
   min_pre_exchange, lazily in copy_arrays/pack_exchange), before restart data
   is packed, at the end of a run (post_run), and when single() is called.
   The per-neighbor copy is rebuilt from the per-atom copy (matching partners
   by tag) only after the neighbor list has been rebuilt. */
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
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void min_pre_exchange() override;
  void post_run() override;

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

  // make the per-neighbor copy match neighbor list `list` (rebuild from the
  // per-atom copy if the list was rebuilt or atoms were reordered).
  void prepare_neighbor_storage(class NeighList *list);
  // the per-neighbor copy was modified (called by the pair after compute)
  void mark_modified() { atoms_stale = 1; }
  // refresh the per-atom copy from the per-neighbor copy if it is stale
  void sync_to_atoms();

  // per-atom data, indexed by local atom index
  int *npartner;
  tagint **partner;    // [nmax][MAXPARTNER]
  double **values;     // [nmax][MAXPARTNER*NVAL]
  int nmax_alloc;

  // per-neighbor data (entries of nbr_list, in ilist order)
  double *nbr_hist;            // [nbr_max*NVAL]
  unsigned char *nbr_touch;    // [nbr_max]
  tagint *nbr_tag;             // [nbr_max] partner tag of the entry (set at rebuild)
  bigint *nbr_off;             // [nbr_offmax] offset of ilist entry ii
  int *nbr_i;                  // [nbr_max] local index i of the entry (owner atom)
  int *nbr_j;                  // [nbr_max] local index j of the entry (NEIGHMASK applied)

 private:
  bigint nbr_max, nbr_total;
  int nbr_offmax;
  class NeighList *nbr_list;
  bigint nbr_ncalls;
  int nbr_inum, nbr_nlocal;
  int nbr_valid;      // per-neighbor copy matches nbr_list and current atom order
  int atoms_stale;    // per-neighbor copy newer than the per-atom copy
  int warned;

  void invalidate_after_sync();
  void append(int i, tagint t, const double *h, double sign);
};

}    // namespace LAMMPS_NS

#endif
