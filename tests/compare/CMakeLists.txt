# Image files and the image-diff harness (METHOD.md E3): no device needed.
keylight_add_test(NAME compare_image_io LABELS unit SOURCES image_io_test.cpp
  LIBS keylight_common opencv_core opencv_imgcodecs)
keylight_add_test(NAME compare_image_diff LABELS unit SOURCES image_diff_test.cpp
  LIBS keylight_compare opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
keylight_add_test(NAME compare_golden LABELS unit SOURCES golden_test.cpp
  LIBS keylight_compare nlohmann_json::nlohmann_json)
