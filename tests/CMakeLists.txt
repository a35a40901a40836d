find_package(Catch2 2.13 REQUIRED)

add_library(keylight_test_main OBJECT support/test_main.cpp support/test_support.cpp)
add_library(keylight_test_cl OBJECT support/cl_fixture.cpp)
target_link_libraries(keylight_test_cl PUBLIC keylight_test_main keylight_host)
target_link_libraries(keylight_test_main PUBLIC Catch2::Catch2 keylight_common)
target_compile_definitions(keylight_test_main PUBLIC
  KEYLIGHT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/../shared/datasets"
  KEYLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KEYLIGHT_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(keylight_test_main PUBLIC ${PROJECT_SOURCE_DIR})

# keylight_add_test(NAME name LABELS l... SOURCES s... LIBS lib... [ARGS catch-args...]
#                   [TIMEOUT seconds])
# One ctest entry per call; exit code 77 means "skipped, with the reason printed".
function(keylight_add_test)
  cmake_parse_arguments(T "" "NAME;TARGET;TIMEOUT" "LABELS;SOURCES;LIBS;ARGS;ENV" ${ARGN})
  if(NOT T_TARGET)
    set(T_TARGET ${T_NAME})
  endif()
  if(T_SOURCES)
    add_executable(${T_TARGET} ${T_SOURCES})
    target_link_libraries(${T_TARGET} PRIVATE keylight_test_main keylight_flags ${T_LIBS})
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_TARGET} ${T_ARGS})
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" SKIP_RETURN_CODE 77
    ENVIRONMENT "${T_ENV}")
  if(T_TIMEOUT)
    set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

set(KEYLIGHT_TEST_DIRS io compare reference kernel image cli stress viewer bundle python package distributed CACHE STRING "Test folders to build")
foreach(dir IN LISTS KEYLIGHT_TEST_DIRS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
