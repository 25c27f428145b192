#include "fix_paper_history.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

#include <cstring>

using namespace LAMMPS_NS;

FixPaperHistory::FixPaperHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), npartner(nullptr), partner(nullptr), values(nullptr), nmax_alloc(0)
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
}

int FixPaperHistory::setmask()
{
  return 0;
}

double FixPaperHistory::memory_usage()
{
  return (double) nmax_alloc * (sizeof(int) + MAXPARTNER * sizeof(tagint) +
                                MAXPARTNER * NVAL * sizeof(double));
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
  return 2 + npartner[i] * (1 + NVAL);
}

int FixPaperHistory::maxsize_restart()
{
  return 2 + MAXPARTNER * (1 + NVAL);
}
