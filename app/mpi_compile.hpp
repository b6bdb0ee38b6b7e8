#pragma once
// cfid compile started by an MPI launcher (mpirun, srun): the formations shared among the ranks.
// Implemented in mpi_compile.cpp, the only place cfid uses MPI (the cfid library knows nothing of
// it), or by mpi_unavailable.cpp in a build without MPI.

#include <cstdlib>
#include <string>

#include "cfid/offline/library.hpp"

namespace cfid::app {

/// Whether an MPI launcher started this process: OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE,
/// PMI-1/2 launchers (MPICH's, Slurm's srun --mpi=pmi2) PMI_SIZE, PMIx ones (srun --mpi=pmix)
/// PMIX_RANK. Checked before MPI_Init, so that a plain `cfid compile` never starts MPI.
[[nodiscard]] inline bool StartedByMpiLauncher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

/// Compiles the hypotheses in `hypotheses_path` on every rank of MPI_COMM_WORLD and writes the
/// library to `output` from rank 0: rank 0 hands the formations out one at a time, in file
/// order, to whichever rank is free (itself included, on a second thread), each rank compiling
/// one at a time on one core; the ranks exchange them in the library file's formation records,
/// each decides the nesting's pairs whose outer cone it compiled, and rank 0 assembles and saves
/// the library, byte for byte the one a single process writes. Rank 0 reports the progress of
/// all ranks through `options.progress`, from its main thread.
///
/// A failure on any rank (the first failing formation in file order, as in a one-process
/// compile) is printed by rank 0 as the one line a one-process compile prints, before any rank
/// ends; then every rank finalises MPI and exits with that compile's status (2, or 3 for a bug).
/// @param options `options.jobs` must be 1: start one rank per core instead
/// @throws cfid::Error only if this cfid was built without MPI (app/mpi_unavailable.cpp).
void CompileOnMpiRanks(const std::string& hypotheses_path, const std::string& output,
                       const CompileOptions& options);

}  // namespace cfid::app
