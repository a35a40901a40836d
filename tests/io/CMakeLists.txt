# Readers, writers and transfer functions of common/: no device, no shared data (except io_datasets,
# which skips with a message when ../shared/datasets is absent).
find_package(BZip2 REQUIRED) # the format tests write bzip2 data
keylight_add_test(NAME io_volume LABELS unit
  SOURCES volume_io_test.cpp volume_test.cpp volume_formats_test.cpp volume_part_test.cpp
  LIBS keylight_common keylight_reference keylight_compare ZLIB::ZLIB BZip2::BZip2)
keylight_add_test(NAME io_transfer_function LABELS unit
  SOURCES transfer_function_test.cpp LIBS keylight_common)
keylight_add_test(NAME io_progress LABELS unit
  SOURCES progress_test.cpp LIBS keylight_common)
keylight_add_test(NAME io_datasets LABELS unit
  SOURCES datasets_test.cpp LIBS keylight_common)

# keylight's tables against VTK's vtkColorTransferFunction / vtkPiecewiseFunction, through
# Debian's python3-vtk9 (the test skips with 77 where it is not installed).
add_executable(tf_table_dump tf_table_dump.cpp)
target_link_libraries(tf_table_dump PRIVATE keylight_common keylight_reference keylight_flags
  nlohmann_json::nlohmann_json)
find_program(KEYLIGHT_SYSTEM_PYTHON python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
if(KEYLIGHT_SYSTEM_PYTHON)
  add_test(NAME io_tf_vtk_reference
    COMMAND ${KEYLIGHT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vtk_reference_test.py
            ${PROJECT_SOURCE_DIR}/data/paraview_presets.json $<TARGET_FILE:tf_table_dump>
            ${CMAKE_CURRENT_BINARY_DIR}/tf_vtk_reference)
  set_tests_properties(io_tf_vtk_reference PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
  # The reference renderer's own evaluation (reference/transfer_function.cpp) against VTK too.
  add_test(NAME io_tf_vtk_reference_own
    COMMAND ${KEYLIGHT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vtk_reference_test.py
            ${PROJECT_SOURCE_DIR}/data/paraview_presets.json $<TARGET_FILE:tf_table_dump>
            ${CMAKE_CURRENT_BINARY_DIR}/tf_vtk_reference_own reference)
  set_tests_properties(io_tf_vtk_reference_own PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()
