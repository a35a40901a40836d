#include "app/render_distributed.h"
#include "common/error.h"

namespace keylight::cli {

void runDistributed(const DistributedJob& job) {
#ifdef KEYLIGHT_HAVE_DISTRIBUTED
    renderDistributed(job);
#else
    (void)job;
    throw InputError("--distributed: this keylight was built without MPI and IceT (install "
                     "libopenmpi-dev and paraview-dev, then configure with "
                     "-DKEYLIGHT_DISTRIBUTED=AUTO or ON)");
#endif
}

} // namespace keylight::cli
