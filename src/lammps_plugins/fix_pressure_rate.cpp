/* fix shearcal/pressure_rate -- see fix_pressure_rate.h and README.md */

#include "fix_pressure_rate.h"

#include "compute.h"
#include "domain.h"
#include "error.h"
#include "input.h"
#include "modify.h"
#include "update.h"
#include "utils.h"
#include "variable.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixPressureRate::FixPressureRate(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pressure(nullptr), p_mean(0.0), rate_raw(0.0), rate(0.0)
{
  // fix ID group style c_ID P gain max_rate start L0x L0y L0z out dLx rLx dLy rLy dLz rLz
  if (narg != 18 || strncmp(arg[3], "c_", 2) != 0 || strcmp(arg[7], "start") != 0 ||
      strcmp(arg[11], "out") != 0)
    error->all(FLERR,
               "Illegal fix shearcal/pressure_rate command: expected c_ID P_objective gain "
               "max_rate start L0x L0y L0z out dLx rLx dLy rLy dLz rLz");
  compute_id = arg[3] + 2;
  p_objective = utils::numeric(FLERR, arg[4], false, lmp);
  gain = utils::numeric(FLERR, arg[5], false, lmp);
  max_rate = utils::numeric(FLERR, arg[6], false, lmp);
  if (!(p_objective > 0.0)) error->all(FLERR, "Fix shearcal/pressure_rate: P_objective must be > 0");
  if (!(max_rate >= 0.0)) error->all(FLERR, "Fix shearcal/pressure_rate: max_rate must be >= 0");
  for (int d = 0; d < 3; d++) start_names[d] = arg[8 + d];
  for (int k = 0; k < 6; k++) {
    out_names[k] = arg[12 + k];
    int iv = input->variable->find(arg[12 + k]);
    if (iv < 0) {
      // internal_create takes a non-const name
      std::string name = arg[12 + k];
      iv = input->variable->internal_create(&name[0], 0.0);
    } else if (!input->variable->internalstyle(iv)) {
      error->all(FLERR, "Fix shearcal/pressure_rate: variable {} exists and is not internal-style",
                 arg[12 + k]);
    }
    out_vars[k] = iv;
  }
  nevery = 1;
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  for (int d = 0; d < 3; d++) length0[d] = 0.0;
}

int FixPressureRate::setmask()
{
  return END_OF_STEP;
}

void FixPressureRate::init()
{
  pressure = modify->get_compute_by_id(compute_id);
  if (!pressure) error->all(FLERR, "Fix shearcal/pressure_rate: compute {} does not exist", compute_id);
  if (!pressure->vector_flag || pressure->size_vector < 3)
    error->all(FLERR, "Fix shearcal/pressure_rate: compute {} has no pressure tensor", compute_id);
  // the variables may have been redefined (and re-indexed) since the last run
  for (int k = 0; k < 6; k++) {
    out_vars[k] = input->variable->find(out_names[k].c_str());
    if (out_vars[k] < 0 || !input->variable->internalstyle(out_vars[k]))
      error->all(FLERR, "Fix shearcal/pressure_rate: internal variable {} is gone", out_names[k]);
  }
  // the box at the start of this run, as a formula's v_ reference reads it: via retrieve()
  for (int d = 0; d < 3; d++) {
    char *s = input->variable->retrieve(start_names[d].c_str());
    if (!s) error->all(FLERR, "Fix shearcal/pressure_rate: variable {} does not exist", start_names[d]);
    if (!utils::is_double(s))
      error->all(FLERR, "Fix shearcal/pressure_rate: variable {} is not a number", start_names[d]);
    length0[d] = atof(s);
  }
}

void FixPressureRate::setup(int)
{
  end_of_step();
}

void FixPressureRate::end_of_step()
{
  const bigint step = update->ntimestep;
  if (pressure->invoked_vector != step) pressure->compute_vector();
  // the virial must be tallied on the next step as well
  modify->addstep_compute(step + 1);
  const double *p = pressure->vector;
  const double sum = p[0] + p[1] + p[2];
  p_mean = sum / 3.0;
  rate_raw = gain * (sum / (3.0 * p_objective) - 1.0);
  rate = (rate_raw > max_rate) ? max_rate : ((rate_raw < -max_rate) ? -max_rate : rate_raw);
  const double dt = update->dt;
  const double len[3] = {domain->xprd, domain->yprd, domain->zprd};
  for (int d = 0; d < 3; d++) {
    input->variable->internal_set(out_vars[2 * d], len[d] - length0[d] + dt * len[d] * rate);
    input->variable->internal_set(out_vars[2 * d + 1], len[d] * rate);
  }
}

double FixPressureRate::compute_scalar()
{
  return rate;
}

double FixPressureRate::compute_vector(int i)
{
  return (i == 0) ? p_mean : ((i == 1) ? rate_raw : rate);
}
