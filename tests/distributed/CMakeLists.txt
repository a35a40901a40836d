# `mpirun -np N keylight render --distributed` against the single-process render (issue 14,
# host/distributed.h): label `distributed`. Every entry runs (and skips with 77 and the reason)
# in a build without MPI and IceT. Volumes are generated per run (make_volume.py): 61 x 53 x 67
# uint16 with spacing 1, 0.8, 1.3, which 2, 3 and 4 ranks do not divide.
if(KEYLIGHT_HAVE_DISTRIBUTED)
  set(built ON)
else()
  set(built OFF)
endif()
set(script ${CMAKE_CURRENT_SOURCE_DIR}/distributed_test.sh)
# keylight_distributed_test(NAME NP VOLUME [flags...])
function(keylight_distributed_test name np volume)
  set(test distributed_${name}_np${np})
  add_test(NAME ${test} COMMAND bash ${script} $<TARGET_FILE:keylight> ${built} ${name} ${np}
    ${volume} ${ARGN})
  # PROCESSORS 2: one mpirun at a time on a 2-core machine (ctest -j2).
  set_tests_properties(${test} PROPERTIES LABELS distributed SKIP_RETURN_CODE 77 PROCESSORS 2
    TIMEOUT 180)
endfunction()

# The light along z, the split axis (the pipeline), one sweep: every rank count 1..4.
foreach(np 1 2 3 4)
  keylight_distributed_test(along-z ${np} raw --split z --light 0.1,0.05,-1 --axis-blend off)
endforeach()
# Upwards, RDRS10 (the direct factor crosses too), camera below the volume (reversed order).
keylight_distributed_test(rdrs10-up 3 raw --split z --mode RDRS10 --light 0.2,0,1 --camera 30,-35,3.5)
# Perpendicular to the split: the per-slice row exchange (x: u = y; y: u = x).
keylight_distributed_test(across-x 2 raw --mode GI --light 1,0.3,0.2 --axis-blend off)
keylight_distributed_test(across-y 4 raw --split z --mode GI+L --light 0.1,-1,0.4 --axis-blend off)
# The largest reach across the split: z (split) dominant, the blended y sweep with a lateral
# offset of 1.11 cells per slice along z: its taps read 3 rows across, and it writes the light
# volume directly, ghost rows included (kGhost = 3 fails this; a sweep along x stores from the
# ring after the exchange).
keylight_distributed_test(reach 3 raw --split z --mode GI --light 0.08,0.72,1.3)
# --split auto for a light along z: slabs along y (the file read row block by row block, the
# axes swapped), the sweep across them; a pipeline along x (--split x).
keylight_distributed_test(auto-split 4 raw --light 0.1,0.05,-1 --axis-blend off)
keylight_distributed_test(pipeline-x 3 raw --split x --mode GI+O --light -1,0.2,0.1)
# Axis blending: three sweeps near the corner diagonal; x and z near their edge diagonal.
keylight_distributed_test(corner-blend 3 raw --mode GI+L+O --light -1,-1,-1)
keylight_distributed_test(edge-blend 2 raw --mode GI+O --light 1,0.1,0.9)
# A header format (gzip NRRD: decoded whole, the slab kept), orthographic from the side.
keylight_distributed_test(nrrd-ortho 4 nrrd --ortho --camera 60,0,3 --light 0.7,0.7,-0.3)
# An oblique volume (space directions rotated 25 degrees): the camera and lights turned into the
# box's frame on every rank as in one process; --split auto from the box-frame light.
keylight_distributed_test(oblique 3 oblique --mode GI+L+O --light 0.6,-0.3,-1)
# Parts read by slices (readVolumePart): a raw MetaImage stored permuted with x flipped, split
# along x (the file's flipped axis 1); a detached raw NRRD with byte skip -1, --split auto.
keylight_distributed_test(mha-flip 3 mha --split x --mode GI+L --light 0.3,-1,0.2)
keylight_distributed_test(nhdr-skip 4 nhdr --mode GI+O --light 0.2,0.1,1)
# The eye inside the volume's z range (composite order from the eye's slab outwards).
keylight_distributed_test(eye-inside 3 raw --camera 10,2,1.6 --fov 50)
# The built-in scene (generated on every rank, cropped), another up axis.
keylight_distributed_test(scene 2 scene --up +y --light 0,-1,-0.5)
# Pre-integration (docs/model.md "Distributed rendering"): a segment counts in the part that
# holds its centroid, f_b carried from the sample in front of the slab; towards +z and -z across
# 4 slabs at step 1 (GI+L+O: the cues at centroids next to the boundaries; from below with every
# voxel visible, so the first segments of rays entering the bottom face lie before the box), and
# at the largest step the ghost layers allow (3; split, which reads g at the segments' ends: 2)
# with slabs along y.
keylight_distributed_test(preintegrated 4 raw --split z --mode GI+L+O --integration preintegrated --step 1 --light 0.1,0.05,-1)
keylight_distributed_test(preintegrated-up 3 raw --split z --mode GI+L+O --integration preintegrated --step 1 --light 0.2,0,1 --camera 30,-35,3.5 --window -60000,60000)
keylight_distributed_test(preintegrated-step3 3 raw --split y --mode GI+O --integration preintegrated --step 3 --light 0.3,1,0.2)
keylight_distributed_test(split 4 raw --split z --mode GI+L+O --integration split --step 1 --light 0.1,0.05,-1)
keylight_distributed_test(split-up 3 raw --split z --mode GI+L+O --integration split --step 1 --light 0.2,0,1 --camera 30,-35,3.5 --window -60000,60000)
keylight_distributed_test(split-step2 3 raw --split y --mode GI+O --integration split --step 2 --light 0.3,1,0.2)

# Failures: the last rank's slices missing from the file (only it fails: one message, every
# rank ends, no hang, no image); too many ranks for the slices and a device that does not exist
# (all fail: still one message);
# --distributed without mpirun (exit 1 with the reason).
keylight_distributed_test(fail-cut 3 cut)
set_tests_properties(distributed_fail-cut_np3 PROPERTIES ENVIRONMENT "FAIL_EXPECT=rank 2 of 3: .*bytes")
keylight_distributed_test(fail-ranks 3 tiny)
set_tests_properties(distributed_fail-ranks_np3 PROPERTIES ENVIRONMENT "FAIL_EXPECT=rank 0 of 3: .*at least 4")
keylight_distributed_test(fail-device 3 scene --device no-such-device)
set_tests_properties(distributed_fail-device_np3 PROPERTIES ENVIRONMENT "FAIL_EXPECT=rank 0 of 3: --device")
# Out of memory: only the last rank has a limit (KEYLIGHT_MEMORY_LIMIT=1M, MPMD), then every
# rank through --memory-limit; the memory check is collective: one message, every rank ends.
keylight_distributed_test(fail-memory 3 raw --mode GI+L+O)
set_tests_properties(distributed_fail-memory_np3 PROPERTIES ENVIRONMENT "FAIL_EXPECT=rank 2 of 3: out of memory: .*memory limit")
keylight_distributed_test(fail-memory-all 2 nrrd --memory-limit 2M)
set_tests_properties(distributed_fail-memory-all_np2 PROPERTIES ENVIRONMENT "FAIL_EXPECT=rank 0 of 2: out of memory: .*memory limit of 2.0 MiB")
keylight_distributed_test(fail-no-launcher 1 raw)
# Pre-integration beyond the ghost layers' reach: refused before MPI starts, on every rank.
keylight_distributed_test(refuse-preintegrated-step 2 raw --integration preintegrated --step 3.5)
set_tests_properties(distributed_refuse-preintegrated-step_np2 PROPERTIES ENVIRONMENT "FAIL_EXPECT=preintegrated: --step 3.5 is over 3")
keylight_distributed_test(refuse-split-step 2 raw --integration split --step 2.5)
set_tests_properties(distributed_refuse-split-step_np2 PROPERTIES ENVIRONMENT "FAIL_EXPECT=split: --step 2.5 is over 2")
