#include "fix_paper_history.h"

#include "atom.h"
#include "error.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixPaperHistory::FixPaperHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), npartner(nullptr), partner(nullptr), values(nullptr), nmax_alloc(0),
    nbr_hist(nullptr), nbr_touch(nullptr), nbr_tag(nullptr), nbr_off(nullptr), nbr_i(nullptr),
    nbr_j(nullptr), nbr_max(0), nbr_total(0),
    nbr_offmax(0), nbr_list(nullptr), nbr_ncalls(-1), nbr_inum(0), nbr_nlocal(0), nbr_valid(0),
    atoms_stale(0), warned(0)
{
  if (narg != 3) error->all(FLERR, "Illegal fix granular/paper/history command");
  restart_peratom = 1;
  create_attribute = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);

  for (int i = 0; i < atom->nmax; i++) npartner[i] = 0;
}

FixPaperHistory::~FixPaperHistory()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner);
  memory->destroy(partner);
  memory->destroy(values);
  memory->destroy(nbr_hist);
  memory->destroy(nbr_touch);
  memory->destroy(nbr_tag);
  memory->destroy(nbr_off);
  memory->destroy(nbr_i);
  memory->destroy(nbr_j);
}

int FixPaperHistory::setmask()
{
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE;
}

/* ----------------------------------------------------------------------
   atoms are about to be exchanged / sorted / written: save the working copy
------------------------------------------------------------------------- */

void FixPaperHistory::invalidate_after_sync()
{
  sync_to_atoms();
  nbr_valid = 0;
}

void FixPaperHistory::setup_pre_exchange() { invalidate_after_sync(); }
void FixPaperHistory::pre_exchange() { invalidate_after_sync(); }
void FixPaperHistory::min_pre_exchange() { invalidate_after_sync(); }
void FixPaperHistory::post_run() { invalidate_after_sync(); }

void FixPaperHistory::append(int i, tagint t, const double *h, double sign)
{
  const int n = npartner[i];
  if (n >= MAXPARTNER) error->one(FLERR, "granular/paper: too many contacts for one atom");
  partner[i][n] = t;
  double *dst = &values[i][n * NVAL];
  for (int v = 0; v < NVAL; v++) dst[v] = sign * h[v];
  npartner[i] = n + 1;
}

void FixPaperHistory::sync_to_atoms()
{
  if (!nbr_valid || !atoms_stale) return;
  atoms_stale = 0;
  if (neighbor->ncalls != nbr_ncalls)
    error->one(FLERR, "granular/paper history: neighbor list rebuilt before the contact history "
                      "was saved");

  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) npartner[i] = 0;
  tagint *tag = atom->tag;
  const int *ilist = nbr_list->ilist;
  const int *numneigh = nbr_list->numneigh;
  int **firstneigh = nbr_list->firstneigh;
  for (int ii = 0; ii < nbr_inum; ii++) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    const bigint off = nbr_off[ii];
    for (int jj = 0; jj < jnum; jj++) {
      const bigint k = off + jj;
      if (!nbr_touch[k]) continue;
      const int j = jlist[jj] & NEIGHMASK;
      const double *h = &nbr_hist[k * NVAL];
      append(i, nbr_tag[k], h, 1.0);
      if (j < nbr_nlocal) append(j, tag[i], h, -1.0);
    }
  }
}

/* ----------------------------------------------------------------------
   (re)build the per-neighbor working copy for list, if needed
------------------------------------------------------------------------- */

void FixPaperHistory::prepare_neighbor_storage(NeighList *list)
{
  if (nbr_valid && list == nbr_list && neighbor->ncalls == nbr_ncalls) return;
  if (nbr_valid && atoms_stale && !warned) {
    // should not happen: every neighbor-list rebuild is preceded by pre_exchange
    error->warning(FLERR, "granular/paper history: neighbor list changed without saving the "
                          "contact history; the last increments are lost");
    warned = 1;
  }

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  if (inum + 1 > nbr_offmax) {
    nbr_offmax = inum + 1 + inum / 4;
    memory->destroy(nbr_off);
    memory->create(nbr_off, nbr_offmax, "paper_history:nbr_off");
  }
  bigint total = 0;
  for (int ii = 0; ii < inum; ii++) {
    nbr_off[ii] = total;
    total += numneigh[ilist[ii]];
  }
  nbr_off[inum] = total;
  if (total > nbr_max) {
    nbr_max = total + total / 4 + 16;
    memory->destroy(nbr_hist);
    memory->destroy(nbr_touch);
    memory->destroy(nbr_tag);
    memory->destroy(nbr_i);
    memory->destroy(nbr_j);
      memory->create(nbr_hist, nbr_max * NVAL, "paper_history:nbr_hist");
    memory->create(nbr_i, nbr_max, "paper_history:nbr_i");
    memory->create(nbr_j, nbr_max, "paper_history:nbr_j");
    memory->create(nbr_tag, nbr_max, "paper_history:nbr_tag");
    memory->create(nbr_touch, nbr_max, "paper_history:nbr_touch");
  }
  nbr_total = total;

  tagint *tag = atom->tag;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    const int np = npartner[i];
    const tagint *pt = partner[i];
    const bigint off = nbr_off[ii];
    for (int jj = 0; jj < jnum; jj++) {
      const bigint k = off + jj;
      double *h = &nbr_hist[k * NVAL];
      int m = -1;
      const int j = jlist[jj] & NEIGHMASK;
      const tagint t = tag[j];
      nbr_tag[k] = t;
      nbr_i[k] = i;
      nbr_j[k] = j;
      if (np) {
        for (int p = 0; p < np; p++)
          if (pt[p] == t) {
            m = p;
            break;
          }
      }
      if (m >= 0) {
        memcpy(h, &values[i][m * NVAL], NVAL * sizeof(double));
        nbr_touch[k] = 1;
      } else {
        for (int v = 0; v < NVAL; v++) h[v] = 0.0;
        nbr_touch[k] = 0;
      }
    }
  }

  nbr_list = list;
  nbr_ncalls = neighbor->ncalls;
  nbr_inum = inum;
  nbr_nlocal = atom->nlocal;
  nbr_valid = 1;
  atoms_stale = 0;
}

/* ---------------------------------------------------------------------- */

double FixPaperHistory::memory_usage()
{
  return (double) nmax_alloc *
      (sizeof(int) + MAXPARTNER * sizeof(tagint) + MAXPARTNER * NVAL * sizeof(double)) +
      (double) nbr_max * (NVAL * sizeof(double) + 1 + sizeof(tagint) + 2 * sizeof(int)) + (double) nbr_offmax * sizeof(bigint);
}

void FixPaperHistory::grow_arrays(int nmax)
{
  int old = nmax_alloc;
  memory->grow(npartner, nmax, "paper_history:npartner");
  memory->grow(partner, nmax, MAXPARTNER, "paper_history:partner");
  memory->grow(values, nmax, MAXPARTNER * NVAL, "paper_history:values");
  for (int i = old; i < nmax; i++) npartner[i] = 0;
  nmax_alloc = nmax;
}

void FixPaperHistory::copy_arrays(int i, int j, int /*delflag*/)
{
  // atoms are being reordered: the per-atom copy must be current first
  invalidate_after_sync();
  int n = npartner[i];
  npartner[j] = n;
  if (n) {
    memcpy(partner[j], partner[i], n * sizeof(tagint));
    memcpy(values[j], values[i], (size_t) n * NVAL * sizeof(double));
  }
}

void FixPaperHistory::set_arrays(int i)
{
  npartner[i] = 0;
}

int FixPaperHistory::pack_exchange(int i, double *buf)
{
  invalidate_after_sync();
  int m = 0;
  buf[m++] = npartner[i];
  for (int k = 0; k < npartner[i]; k++) {
    buf[m++] = ubuf(partner[i][k]).d;
    for (int v = 0; v < NVAL; v++) buf[m++] = values[i][k * NVAL + v];
  }
  return m;
}

int FixPaperHistory::unpack_exchange(int nlocal, double *buf)
{
  // a new owned atom: the per-neighbor copy cannot be reused
  invalidate_after_sync();
  int m = 0;
  npartner[nlocal] = static_cast<int>(buf[m++]);
  for (int k = 0; k < npartner[nlocal]; k++) {
    partner[nlocal][k] = (tagint) ubuf(buf[m++]).i;
    for (int v = 0; v < NVAL; v++) values[nlocal][k * NVAL + v] = buf[m++];
  }
  return m;
}

int FixPaperHistory::pack_restart(int i, double *buf)
{
  sync_to_atoms();
  int m = 1;
  buf[m++] = npartner[i];
  for (int k = 0; k < npartner[i]; k++) {
    buf[m++] = ubuf(partner[i][k]).d;
    for (int v = 0; v < NVAL; v++) buf[m++] = values[i][k * NVAL + v];
  }
  buf[0] = m;
  return m;
}

void FixPaperHistory::unpack_restart(int nlocal, int nth)
{
  nbr_valid = 0;
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  int n = static_cast<int>(extra[nlocal][m++]);
  if (n > MAXPARTNER) error->one(FLERR, "granular/paper history: too many partners in restart");
  npartner[nlocal] = n;
  for (int k = 0; k < n; k++) {
    partner[nlocal][k] = (tagint) ubuf(extra[nlocal][m++]).i;
    for (int v = 0; v < NVAL; v++) values[nlocal][k * NVAL + v] = extra[nlocal][m++];
  }
}

int FixPaperHistory::size_restart(int i)
{
  sync_to_atoms();
  return 2 + npartner[i] * (1 + NVAL);
}

int FixPaperHistory::maxsize_restart()
{
  return 2 + MAXPARTNER * (1 + NVAL);
}
