# `cmake --install build --prefix P`: the public headers under P/include/keylight/, the static
# libraries (kernels embedded) under P/lib/, the `keylight` command, and
# P/lib/cmake/Keylight/KeylightConfig.cmake so that find_package(Keylight CONFIG) gives
# Keylight::keylight. tests/package builds a consumer against such an install.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Keylight::keylight: everything a consumer links, with <keylight/keylight.h> on its include path.
add_library(keylight_lib INTERFACE)
add_library(Keylight::keylight ALIAS keylight_lib)
set_target_properties(keylight_lib PROPERTIES EXPORT_NAME keylight)
target_include_directories(keylight_lib INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(keylight_lib INTERFACE keylight_host keylight_compare keylight_reference
  keylight_common)

# The headers as installed: copied at build time with their includes spelled keylight/...
file(GLOB_RECURSE keylight_public_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/common/*.h ${PROJECT_SOURCE_DIR}/host/*.h
  ${PROJECT_SOURCE_DIR}/compare/*.h ${PROJECT_SOURCE_DIR}/reference/*.h
  ${PROJECT_SOURCE_DIR}/include/keylight/*.h)
list(APPEND keylight_public_headers kernels/shared_types.clh) # host/light_volume.h includes it
set(header_sources "")
set(header_outputs "")
foreach(header IN LISTS keylight_public_headers)
  string(REGEX REPLACE "^include/keylight/" "" installed "${header}")
  list(APPEND header_sources ${PROJECT_SOURCE_DIR}/${header})
  list(APPEND header_outputs ${PROJECT_BINARY_DIR}/include/keylight/${installed})
endforeach()
add_custom_command(
  OUTPUT ${header_outputs}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT_DIR=${PROJECT_BINARY_DIR}/include
          "-DHEADERS=${keylight_public_headers}" -P ${PROJECT_SOURCE_DIR}/cmake/public_headers.cmake
  DEPENDS ${header_sources} ${PROJECT_SOURCE_DIR}/cmake/public_headers.cmake
  COMMENT "Preparing the installed headers"
  VERBATIM)
add_custom_target(keylight_installed_headers ALL DEPENDS ${header_outputs})

install(TARGETS keylight_lib keylight_common keylight_kernels keylight_host keylight_compare
  keylight_reference keylight_flags keylight_warnings keylight_sanitizers
  EXPORT KeylightTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS keylight RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_BINARY_DIR}/include/keylight DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT KeylightTargets NAMESPACE Keylight::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Keylight)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/KeylightConfig.cmake.in
  ${PROJECT_BINARY_DIR}/KeylightConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Keylight)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/KeylightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/KeylightConfig.cmake
  ${PROJECT_BINARY_DIR}/KeylightConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Keylight)
