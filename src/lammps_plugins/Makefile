# Builds shearcal_granular.so against the headers shipped in the LAMMPS PyPI wheel.
ROOT      ?= $(abspath ../..)
VENV      ?= $(ROOT)/.venv
LMPINC    ?= $(VENV)/lib/python3.11/site-packages/lammps/include/lammps
MPIINC    ?= $(VENV)/include
BUILDDIR  ?= $(CURDIR)/build
CXX       ?= g++
# x86-64-v2 (SSE4.2; no AVX/FMA, so results are bitwise those of generic x86-64):
# runs on any x86_64 CPU since ~2009.  -fno-math-errno lets sqrt() be one instruction.
# The pair kernel has a second, AVX build selected at run time (see pair_granular_paper.cpp).
# SLP vectorization is off: on the 3-component kernel it only adds shuffles and spills
# (+13-15 % instructions, measured with callgrind).
# -fno-trapping-math: lets the compiler if-convert the contact kernel (compute both sides of
# a branch, then select), so that its loop over a block of contacts is vectorized across
# contacts.  It does not change any computed value (no reassociation, no contraction).
ARCHFLAGS ?= -march=x86-64-v2
CXXFLAGS  ?= -O3 $(ARCHFLAGS) -fno-math-errno -fno-trapping-math -fno-tree-slp-vectorize -std=c++17 -fPIC -Wall -Wextra -Wno-unused-parameter
DEFS      = -DLAMMPS_SMALLBIG -DLAMMPS_GZIP -DLAMMPS_JPEG

SRC = plugin.cpp pair_granular_paper.cpp fix_paper_history.cpp fix_pressure_rate.cpp fix_restart_state.cpp
HDR = lammpsplugin_decl.h pair_granular_paper.h fix_paper_history.h fix_pressure_rate.h fix_restart_state.h
OBJ = $(patsubst %.cpp,$(BUILDDIR)/%.o,$(SRC))
LIB = $(BUILDDIR)/shearcal_granular.so

all: $(LIB)

$(BUILDDIR)/%.o: %.cpp $(HDR) Makefile
	@mkdir -p $(BUILDDIR)
	$(CXX) $(CXXFLAGS) $(DEFS) -I. -I$(LMPINC) -I$(MPIINC) -c $< -o $@

# symbols from liblammps / libmpi are resolved by the host lmp process
$(LIB): $(OBJ)
	$(CXX) -shared -o $@ $(OBJ)

clean:
	rm -f $(OBJ) $(LIB)

.PHONY: all clean
