#pragma once
// `keylight render --distributed` (host/distributed.h), in builds with and without MPI + IceT.
#include "host/distributed.h"

namespace keylight::cli {

/// Renders the job on MPI_COMM_WORLD; in a build without the distributed component, or where no
/// MPI launcher started the process, an InputError that says so (exit 1).
void runDistributed(const DistributedJob& job);

} // namespace keylight::cli
