/* Minimal, ABI-compatible re-declaration of LAMMPS' src/lammpsplugin.h
   (not shipped with the PyPI wheel).  Layout must match the struct used by
   the PLUGIN package of LAMMPS 22 Jul 2025. */
#ifndef SHEARCAL_LAMMPSPLUGIN_DECL_H
#define SHEARCAL_LAMMPSPLUGIN_DECL_H

extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

// version string of the LAMMPS build this plugin targets (version.h is not shipped)
#define SHEARCAL_LAMMPS_VERSION "22 Jul 2025"

#endif
