// CompileOnMpiRanks in a cfid built without MPI (CMake found none): started by mpirun, every
// rank would compile everything, so say how to get the shared compile instead.

#include "mpi_compile.hpp"

#include "cfid/common/error.hpp"

namespace cfid::app {

void CompileOnMpiRanks(const std::string&, const std::string&, const CompileOptions&) {
  throw Error("started by an MPI launcher, but this cfid was built without MPI: install OpenMPI "
              "(scripts/install-deps.sh) and rebuild, or run cfid compile without mpirun");
}

}  // namespace cfid::app
