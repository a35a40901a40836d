# The OpenCL C sources, embedded into the binary at build time (STYLE.md: real .cl files).
file(GLOB KEYLIGHT_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cl ${CMAKE_CURRENT_SOURCE_DIR}/*.clh)
list(SORT KEYLIGHT_KERNEL_FILES)
set(KEYLIGHT_KERNEL_FILES ${KEYLIGHT_KERNEL_FILES} PARENT_SCOPE)
set(generated ${CMAKE_BINARY_DIR}/generated/kernel_sources.cpp)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${generated} "-DSOURCES=${KEYLIGHT_KERNEL_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${KEYLIGHT_KERNEL_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)
add_library(keylight_kernels STATIC ${generated})
target_include_directories(keylight_kernels PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
