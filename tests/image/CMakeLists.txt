# OpenCL against the independent reference renderer (METHOD.md E1) and against the goldens in
# reference_images/ (made by the reference renderer through scripts/approve_images). Each runs
# under both PoCL work-group methods, which catch barrier and local-memory mistakes differently.
add_executable(image_tests
  volume_agreement_test.cpp
  image_agreement_test.cpp
  golden_test.cpp
  batch_test.cpp
  storage_agreement_test.cpp
  orientation_test.cpp)
target_link_libraries(image_tests PRIVATE keylight_test_main keylight_test_cl keylight_reference
  keylight_compare keylight_flags)
target_compile_definitions(image_tests PRIVATE
  KEYLIGHT_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/reference_images"
  KEYLIGHT_FAILURE_DIR="${PROJECT_BINARY_DIR}/image_failures"
  KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(image_tests keylight)
foreach(method loopvec cbs)
  foreach(group shape-agreement light-agreement scene-agreement golden batch storage-agreement
          storage-agreement-half-g)
    keylight_add_test(NAME image_${group}_${method} TARGET image_tests LABELS image
      ARGS "[${group}]" ENV "POCL_WORK_GROUP_METHOD=${method}")
  endforeach()
  foreach(dataset bucky nucleon headsq_quarter walnut_ct bonsai_zfp8)
    keylight_add_test(NAME image_dataset_${dataset}_${method} TARGET image_tests LABELS "image;dataset"
      ARGS "[dataset-agreement]" ENV "POCL_WORK_GROUP_METHOD=${method};KEYLIGHT_TEST_DATASET=${dataset}")
  endforeach()
endforeach()
# Oblique orientation (issue 17): only the host's camera and light setup differ, so one
# work-group method is enough.
keylight_add_test(NAME image_orientation-agreement TARGET image_tests LABELS image
  ARGS "[orientation-agreement]")
# Every kernel variant the product runs on this machine meets the reference and the goldens, not
# only the default one (lane kernels, buffers, skipping) above: the one-ray and one-cell kernels
# that GPUs run (--no-lanes), skipping off (--no-skip), image sampling (hardware-style filtering in
# software on PoCL, where the one-ray/one-cell kernels run too), and their combinations; storage
# formats through the storage-agreement groups. Variant entries run under loopvec only, and not
# under the sanitizers (.ci/run): their host code is the default entries'.
set(variant_envs
  "images|KEYLIGHT_SAMPLING=image"
  "nolanes|KEYLIGHT_TEST_LANES=off"
  "noskip|KEYLIGHT_TEST_SKIP=off"
  "nolanes-noskip|KEYLIGHT_TEST_LANES=off,KEYLIGHT_TEST_SKIP=off"
  "images-noskip|KEYLIGHT_SAMPLING=image,KEYLIGHT_TEST_SKIP=off")
foreach(entry IN LISTS variant_envs)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 variant)
  list(GET parts 1 env)
  string(REPLACE "," ";" env "${env}")
  set(groups scene-agreement light-agreement golden)
  if(NOT variant MATCHES "noskip")
    # Skipping does not touch the storage decoding: the storage formats run with skipping on.
    list(APPEND groups storage-agreement storage-agreement-half-g)
  endif()
  foreach(group IN LISTS groups)
    keylight_add_test(NAME image_${group}_${variant} TARGET image_tests LABELS "image;variant"
      ARGS "[${group}]" ENV "${env}")
  endforeach()
  foreach(dataset bucky nucleon headsq_quarter walnut_ct bonsai_zfp8)
    keylight_add_test(NAME image_dataset_${dataset}_${variant} TARGET image_tests
      LABELS "image;dataset;variant" ARGS "[dataset-agreement]"
      ENV "${env};KEYLIGHT_TEST_DATASET=${dataset}")
  endforeach()
endforeach()
