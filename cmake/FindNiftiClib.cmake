# nifti_clib's NIfTI-2 library (Debian's libnifti2-dev), as the imported
# target NiftiClib::nifti2. A find module of our own because the package's
# NIFTIConfig.cmake on Debian 12 points at /usr/lib/libznz.so.3.0.0, which the
# package installs under /usr/lib/x86_64-linux-gnu instead (find_package(NIFTI
# CONFIG) fails).
find_path(NiftiClib_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti)
find_library(NiftiClib_LIBRARY nifti2)
find_library(NiftiClib_ZNZ_LIBRARY znz)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(NiftiClib REQUIRED_VARS NiftiClib_LIBRARY NiftiClib_ZNZ_LIBRARY NiftiClib_INCLUDE_DIR)
if(NiftiClib_FOUND AND NOT TARGET NiftiClib::nifti2)
  find_package(ZLIB REQUIRED)
  add_library(NiftiClib::nifti2 UNKNOWN IMPORTED)
  set_target_properties(NiftiClib::nifti2 PROPERTIES
    IMPORTED_LOCATION "${NiftiClib_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${NiftiClib_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${NiftiClib_ZNZ_LIBRARY};ZLIB::ZLIB;m")
endif()
