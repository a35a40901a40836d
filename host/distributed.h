#pragma once
// Distributed rendering on MPI and IceT (`mpirun -np N keylight render VOLUME --distributed`;
// docs/model.md "Distributed rendering"). The volume is split into N slabs along z; rank r reads
// its slab plus kGhost layers on each side, computes its g and light volumes, ray casts its slab
// to premultiplied RGBA over black, and IceT blends the N images in front-to-back order onto
// rank 0, which writes the image. The light sweep crosses the ranks: along z as a pipeline (a
// rank's entry slice comes from the rank upstream), along x or y in lock step with the boundary
// rows of every slice exchanged. The result equals the single-process render to float rounding.
// This header needs neither MPI nor IceT; the library that implements it is built only with them.
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume_io.h"

#include <optional>
#include <string>

namespace keylight {

/// What `keylight render --distributed` renders.
struct DistributedJob {
    std::string volume; ///< the file; "" renders the built-in scene (sceneSize)
    int sceneSize = 160;
    std::optional<RawLayout> layout; ///< headerless raw (--dims, --type, ...)
    std::optional<glm::dvec2> window;
    TransferFunction tf;
    RenderParams params;
    std::string output, floatOutput; ///< written by rank 0 (checked before by every rank)
    std::string device;              ///< --device
    std::string memoryLimit; ///< --memory-limit per rank ("": $KEYLIGHT_MEMORY_LIMIT, if set)
    int splitAxis = -1;      ///< 0, 1, 2 (--split x, y, z); -1: splitAxisFor the light
    bool lanes = true;       ///< light sweep and ray cast in lanes on CPU devices (--no-lanes)
    bool quiet = false, profile = false;
};

/// Ghost layers on each side of a slab: trilinear (1) plus the gradient (1) for the ray cast, the
/// shape filter's neighbours (1 more for g), and the perpendicular light sweep's reach of 3 rows
/// (bilinear corners of taps up to 1 + 1/rho0 cells away) plus the row the ray cast reads.
constexpr int kGhost = 4;
/// The largest step (Delta / Delta0) of a pre-integrated distributed render: a segment counts in
/// the part that holds its centroid, and its ends, where f is sampled, lie up to
/// step * Delta0 / s_z <= step slices from it, their trilinear corners one more: kGhost - 1
/// (docs/model.md "Distributed rendering").
constexpr double kMaxPreintegratedStep = kGhost - 1;
/// The same for Integration::Split, which samples g at the ends too, exact on kGhost - 1 ghost
/// layers: kGhost - 2.
constexpr double kMaxSplitStep = kGhost - 2;

/// Rank r's part of nz slices: own slices [z0, z1) (balanced, the first nz % ranks get one
/// more), read with ghosts [lo, hi) = [max(0, z0 - ghost), min(nz, z1 + ghost)).
struct Slab {
    int z0 = 0, z1 = 0, lo = 0, hi = 0;
};
Slab slabOf(int nz, int rank, int ranks, int ghost = kGhost);

/// Front-to-back order of the slabs for the camera (IceT's composite order): the slab holding
/// the eye's z first, then those below it downwards, then those above it upwards (a ray crosses
/// one of the two groups only); orthographic: by the sign of the view direction's z.
std::vector<int> slabOrder(const std::vector<Slab>& slabs, double eyeVoxelZ, double forwardZ,
                           bool orthographic);

/// The split axis for a key light (--split auto): the axis along which the index-space light
/// direction |omega_i| / s_i is smallest (ties: z, then x), so that the main sweep runs across
/// the split, in lock step on every rank, instead of through a pipeline of N ranks.
int splitAxisFor(glm::dvec3 direction, glm::dvec3 spacing);

/// True where an MPI launcher (mpirun, mpiexec, srun) started this process.
bool startedByMpiLauncher();

/// Runs the job on MPI_COMM_WORLD, from MPI_Init to MPI_Finalize. A failure on any rank prints
/// one message (naming the rank) and ends every rank through MPI_Abort(1); returns on success.
/// Throws InputError, before MPI starts, where no launcher started the process.
void renderDistributed(const DistributedJob& job);

} // namespace keylight
