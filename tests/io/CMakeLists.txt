# Readers, writers and transfer functions of common/: no device, no shared data (except io_datasets,
# which skips with a message when ../shared/datasets is absent).
find_package(BZip2 REQUIRED) # the format tests write bzip2 data
keylight_add_test(NAME io_volume LABELS unit
  SOURCES volume_io_test.cpp volume_test.cpp volume_formats_test.cpp
  LIBS keylight_common keylight_reference keylight_compare ZLIB::ZLIB BZip2::BZip2)
keylight_add_test(NAME io_transfer_function LABELS unit
  SOURCES transfer_function_test.cpp LIBS keylight_common)
keylight_add_test(NAME io_datasets LABELS unit
  SOURCES datasets_test.cpp LIBS keylight_common)
