# The installed package (cmake/install.cmake): install this build into a scratch prefix, build
# the consumer project in consumer/ against it with find_package(Keylight CONFIG), and run it on
# the built-in scene.
add_test(NAME package_consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR}
  -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch
  -DGENERATOR=${CMAKE_GENERATOR}
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)
