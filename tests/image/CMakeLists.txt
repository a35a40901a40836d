# OpenCL against the independent reference renderer (METHOD.md E1) and against the goldens in
# reference_images/ (made by the reference renderer through scripts/approve_images). Each runs
# under both PoCL work-group methods, which catch barrier and local-memory mistakes differently.
add_executable(image_tests
  volume_agreement_test.cpp
  image_agreement_test.cpp
  golden_test.cpp
  batch_test.cpp
  storage_agreement_test.cpp)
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
# The image sampling path on PoCL too (hardware-style filtering in software).
keylight_add_test(NAME image_scene-agreement_images TARGET image_tests LABELS image
  ARGS "[scene-agreement]" ENV "KEYLIGHT_SAMPLING=image")
keylight_add_test(NAME image_light-agreement_images TARGET image_tests LABELS image
  ARGS "[light-agreement]" ENV "KEYLIGHT_SAMPLING=image")
foreach(group storage-agreement storage-agreement-half-g)
  keylight_add_test(NAME image_${group}_images TARGET image_tests LABELS image
    ARGS "[${group}]" ENV "KEYLIGHT_SAMPLING=image")
endforeach()
