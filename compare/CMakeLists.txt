# The OpenCV image-diff harness: metrics, difference maps, golden-image checks.
add_library(keylight_compare STATIC
  image_diff.cpp
  golden.cpp)
target_include_directories(keylight_compare PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(keylight_compare
  PUBLIC keylight_common
  PRIVATE keylight_flags nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
