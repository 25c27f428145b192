/* fix shearcal/pressure_rate: the mean-pressure controller of the HSS runs, as fix deform
   "variable" inputs, without re-parsing equal-style formulas every step.

     fix ID group shearcal/pressure_rate c_ID P_objective gain max_rate &
         start L0x L0y L0z out dLx rLx dLy rLy dLz rLz

   Every step (end_of_step, so this fix must be defined before the fix deform that reads it):
     P    = (c_ID[1] + c_ID[2] + c_ID[3]) / 3          (the compute's pressure tensor)
     raw  = gain * ((c_ID[1] + c_ID[2] + c_ID[3]) / (3.0 * P_objective) - 1.0)
     rate = raw clipped to [-max_rate, max_rate]
     dLd  = ld - L0d + dt * ld * rate,   rLd = ld * rate      (d = x, y, z)
   written into the internal-style variables named after "out" (created if missing). L0d are
   read from the variables named after "start" at every run's init, as a v_ reference in a
   formula reads them. These are the operations, in the same order, of the equal-style chain
   they replace (fix ave/time of c_ID, v_erate_raw, v_erate_p, v_dLd, v_rLd), so fix deform
   gets the same doubles. Global scalar: rate; global vector: (P, raw, rate). */
#ifndef SHEARCAL_FIX_PRESSURE_RATE_H
#define SHEARCAL_FIX_PRESSURE_RATE_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixPressureRate : public Fix {
 public:
  FixPressureRate(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  double compute_scalar() override;
  double compute_vector(int) override;

 private:
  std::string compute_id;
  class Compute *pressure;
  double p_objective, gain, max_rate;
  std::string start_names[3], out_names[6];
  int out_vars[6];
  double length0[3];
  double p_mean, rate_raw, rate;
};

}    // namespace LAMMPS_NS

#endif
