/* fix shearcal/restart_state: the per-atom state a restart file lacks, for a resumed run that
   continues the uninterrupted one.

     fix ID all shearcal/restart_state

   LAMMPS restart files hold no forces or torques: a resumed run recomputes them in its setup,
   from a box that fix deform has already moved at the end of the step the file was written on
   (the uninterrupted run computed them before that move), and the first half-step of velocity
   Verlet uses them. With fix deform remap v the positions are also written through
   x2lamda/lamda2x (restart_pbc), which rounds every coordinate. This fix writes x, f and torque
   of each atom into the restart file; after read_restart it puts x back before the setup's
   box remap (setup_pre_exchange) and f, torque after the setup's force computation (setup),
   once. Nothing happens in a run that was not read from a restart file. */
#ifndef SHEARCAL_FIX_RESTART_STATE_H
#define SHEARCAL_FIX_RESTART_STATE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixRestartState : public Fix {
 public:
  static constexpr int NV = 9;    // x[3], f[3], torque[3]

  FixRestartState(class LAMMPS *, int, char **);
  ~FixRestartState() override;
  int setmask() override;
  void setup_pre_exchange() override;
  void setup(int) override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

 private:
  double **saved;    // [nmax][NV], valid after unpack_restart until setup
  int restored;      // 1 from read_restart to the end of the next setup
  int xdone;         // positions already put back in this setup
};

}    // namespace LAMMPS_NS

#endif
