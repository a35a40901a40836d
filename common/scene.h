#pragma once
// The built-in procedural scene: concavities, holes and fine detail, so every cue shows, with no
// data on disk.
#include "common/volume.h"

namespace keylight {

/// The scene at n^3 voxels (default 160), unit spacing, f in [0, 1].
Volume makeBuiltinScene(int n = 160);

} // namespace keylight
