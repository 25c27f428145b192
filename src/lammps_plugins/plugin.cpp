#include "lammpsplugin_decl.h"

#include "fix_paper_history.h"
#include "fix_pressure_rate.h"
#include "fix_restart_state.h"
#include "pair_granular_paper.h"

using namespace LAMMPS_NS;

static Pair *pair_granular_paper_creator(LAMMPS *lmp)
{
  return new PairGranularPaper(lmp);
}

static Fix *fix_paper_history_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPaperHistory(lmp, argc, argv);
}

static Fix *fix_restart_state_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixRestartState(lmp, argc, argv);
}

static Fix *fix_pressure_rate_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPressureRate(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = SHEARCAL_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "granular/paper";
  plugin.info = "Hertz-Mindlin + CDT/EPSD rolling resistance (shearcal) v1.0";
  plugin.author = "shearcal project";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &pair_granular_paper_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "GRANULAR/PAPER/HISTORY";
  plugin.info = "internal contact history storage for pair granular/paper";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_paper_history_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "shearcal/pressure_rate";
  plugin.info = "mean-pressure controller: fix deform variable inputs without formula parsing";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_pressure_rate_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "shearcal/restart_state";
  plugin.info = "positions, forces and torques in restart files, for an exact continuation";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_restart_state_creator;
  (*register_plugin)(&plugin, lmp);
}
