# The reference renderer's analytic invariants (no device needed).
keylight_add_test(NAME reference_shape LABELS unit SOURCES shape_volume_test.cpp LIBS keylight_reference)
keylight_add_test(NAME reference_light LABELS unit SOURCES light_volume_test.cpp LIBS keylight_reference)
keylight_add_test(NAME reference_raycast LABELS unit SOURCES raycast_test.cpp LIBS keylight_reference)
keylight_add_test(NAME reference_light_blur LABELS unit SOURCES light_blur_test.cpp
  LIBS keylight_reference)
keylight_add_test(NAME reference_sizing LABELS unit SOURCES sizing_test.cpp LIBS keylight_reference)
keylight_add_test(NAME reference_transfer_function LABELS unit SOURCES transfer_function_test.cpp
  LIBS keylight_reference)
