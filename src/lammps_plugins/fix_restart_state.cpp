/* fix shearcal/restart_state -- see fix_restart_state.h */

#include "fix_restart_state.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixRestartState::FixRestartState(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), saved(nullptr), restored(0), xdone(0)
{
  if (narg != 3) error->all(FLERR, "Illegal fix shearcal/restart_state command");
  if (!atom->torque_flag) error->all(FLERR, "Fix shearcal/restart_state needs atom torques");
  restart_peratom = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixRestartState::~FixRestartState()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(saved);
}

int FixRestartState::setmask()
{
  // PRE_EXCHANGE only for setup_pre_exchange (pre_exchange itself does nothing)
  return PRE_EXCHANGE;
}

void FixRestartState::setup_pre_exchange()
{
  if (!restored || xdone) return;
  double **x = atom->x;
  for (int i = 0; i < atom->nlocal; i++) memcpy(x[i], &saved[i][0], 3 * sizeof(double));
  xdone = 1;
}

void FixRestartState::setup(int)
{
  if (!restored) return;
  double **f = atom->f;
  double **torque = atom->torque;
  for (int i = 0; i < atom->nlocal; i++) {
    memcpy(f[i], &saved[i][3], 3 * sizeof(double));
    memcpy(torque[i], &saved[i][6], 3 * sizeof(double));
  }
  restored = 0;
}

double FixRestartState::memory_usage()
{
  return (double) atom->nmax * NV * sizeof(double);
}

void FixRestartState::grow_arrays(int nmax)
{
  memory->grow(saved, nmax, NV, "restart_state:saved");
}

void FixRestartState::copy_arrays(int i, int j, int /*delflag*/)
{
  memcpy(saved[j], saved[i], NV * sizeof(double));
}

int FixRestartState::pack_exchange(int i, double *buf)
{
  for (int v = 0; v < NV; v++) buf[v] = saved[i][v];
  return NV;
}

int FixRestartState::unpack_exchange(int nlocal, double *buf)
{
  for (int v = 0; v < NV; v++) saved[nlocal][v] = buf[v];
  return NV;
}

int FixRestartState::pack_restart(int i, double *buf)
{
  buf[0] = NV + 1;
  memcpy(&buf[1], atom->x[i], 3 * sizeof(double));
  memcpy(&buf[4], atom->f[i], 3 * sizeof(double));
  memcpy(&buf[7], atom->torque[i], 3 * sizeof(double));
  return NV + 1;
}

void FixRestartState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  for (int v = 0; v < NV; v++) saved[nlocal][v] = extra[nlocal][m++];
  restored = 1;
  xdone = 0;
}

int FixRestartState::size_restart(int)
{
  return NV + 1;
}

int FixRestartState::maxsize_restart()
{
  return NV + 1;
}
