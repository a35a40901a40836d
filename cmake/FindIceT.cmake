# IceT 2.2 as Debian ships it inside ParaView 5.11 (no CMake config of its own): headers from
# paraview-dev (paraview-5.11/vtkicet/src/include), libraries libvtkIceTCore-pv5.11 and
# libvtkIceTMPI-pv5.11 from paraview. Defines IceT_FOUND and the imported target IceT::IceT
# (core + MPI communicator); IceT_INCLUDE_DIR, IceT_CORE_LIBRARY and IceT_MPI_LIBRARY may be set
# by hand for another installation.
find_path(IceT_INCLUDE_DIR NAMES IceT.h IceTMPI.h
  PATH_SUFFIXES paraview-5.11/vtkicet/src/include vtkicet/src/include IceT)
find_library(IceT_CORE_LIBRARY NAMES vtkIceTCore-pv5.11 IceTCore)
find_library(IceT_MPI_LIBRARY NAMES vtkIceTMPI-pv5.11 IceTMPI)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(IceT
  REQUIRED_VARS IceT_INCLUDE_DIR IceT_CORE_LIBRARY IceT_MPI_LIBRARY)
if(IceT_FOUND AND NOT TARGET IceT::IceT)
  add_library(IceT::IceT INTERFACE IMPORTED)
  set_target_properties(IceT::IceT PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${IceT_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${IceT_MPI_LIBRARY};${IceT_CORE_LIBRARY}")
endif()
mark_as_advanced(IceT_INCLUDE_DIR IceT_CORE_LIBRARY IceT_MPI_LIBRARY)
