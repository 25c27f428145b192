# Builds shearcal_granular.so against the headers shipped in the LAMMPS PyPI wheel.
ROOT      ?= $(abspath ../..)
VENV      ?= $(ROOT)/.venv
LMPINC    ?= $(VENV)/lib/python3.11/site-packages/lammps/include/lammps
MPIINC    ?= $(VENV)/include
BUILDDIR  ?= $(CURDIR)/build
CXX       ?= g++
CXXFLAGS  ?= -O3 -std=c++17 -fPIC -Wall -Wextra -Wno-unused-parameter
DEFS      = -DLAMMPS_SMALLBIG -DLAMMPS_GZIP -DLAMMPS_JPEG

SRC = plugin.cpp pair_granular_paper.cpp fix_paper_history.cpp
HDR = lammpsplugin_decl.h pair_granular_paper.h fix_paper_history.h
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
