# The interactive viewer (`keylight view`): optional, built only when GLFW, Dear ImGui (with its
# GLFW and OpenGL 3 backends, as Debian's libimgui-dev ships them) and OpenGL are installed.
find_package(glfw3 3.3 QUIET)
find_package(OpenGL QUIET)
find_path(KEYLIGHT_IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(KEYLIGHT_IMGUI_LIBRARY imgui)
find_library(KEYLIGHT_STB_LIBRARY stb) # Debian's imgui uses the system stb_truetype/rect_pack
if(NOT glfw3_FOUND OR NOT OpenGL_FOUND OR NOT KEYLIGHT_IMGUI_INCLUDE_DIR OR NOT KEYLIGHT_IMGUI_LIBRARY
   OR NOT KEYLIGHT_STB_LIBRARY)
  message(STATUS "keylight: building without the viewer (install libglfw3-dev libimgui-dev libgl-dev)")
  return()
endif()
message(STATUS "keylight: building the viewer (ImGui ${KEYLIGHT_IMGUI_INCLUDE_DIR})")

add_library(keylight_imgui INTERFACE)
target_include_directories(keylight_imgui SYSTEM INTERFACE ${KEYLIGHT_IMGUI_INCLUDE_DIR})
target_link_libraries(keylight_imgui INTERFACE ${KEYLIGHT_IMGUI_LIBRARY} ${KEYLIGHT_STB_LIBRARY} glfw OpenGL::GL
  ${CMAKE_DL_LIBS})

add_library(keylight_viewer STATIC
  viewer.cpp
  render_worker.cpp
  view_controls.cpp
  tf_editor.cpp
  event_script.cpp)
target_include_directories(keylight_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(keylight_viewer
  PUBLIC keylight_host keylight_common nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE keylight_imgui keylight_flags)
