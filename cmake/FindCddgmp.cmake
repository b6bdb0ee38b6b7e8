# Finds cddlib's GMP build (libcddgmp) and GMP, and defines the imported target Cddgmp::Cddgmp.
#
# Debian's libcdd-dev ships two libraries, libcdd (double) and libcddgmp (GMP rationals), that
# export the same dd_* symbols; its pkg-config file names both, and linking both gives silently
# wrong results. cfid links libcddgmp only: it provides the exact dd_* functions (compiled with
# GMPRATIONAL) and the floating ddf_* ones. Every user of this target must see GMPRATIONAL.
find_path(CDDGMP_INCLUDE_DIR NAMES cddlib/cdd.h)
find_library(CDDGMP_LIBRARY NAMES cddgmp)
find_path(GMP_INCLUDE_DIR NAMES gmp.h gmpxx.h)
find_library(GMP_LIBRARY NAMES gmp)
find_library(GMPXX_LIBRARY NAMES gmpxx)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Cddgmp
  REQUIRED_VARS CDDGMP_LIBRARY CDDGMP_INCLUDE_DIR GMP_LIBRARY GMPXX_LIBRARY GMP_INCLUDE_DIR)

if(Cddgmp_FOUND AND NOT TARGET Cddgmp::Cddgmp)
  add_library(Cddgmp::Cddgmp UNKNOWN IMPORTED)
  set_target_properties(Cddgmp::Cddgmp PROPERTIES
    IMPORTED_LOCATION "${CDDGMP_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CDDGMP_INCLUDE_DIR};${GMP_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "GMPRATIONAL"
    INTERFACE_LINK_LIBRARIES "${GMPXX_LIBRARY};${GMP_LIBRARY}")
endif()
mark_as_advanced(CDDGMP_INCLUDE_DIR CDDGMP_LIBRARY GMP_INCLUDE_DIR GMP_LIBRARY GMPXX_LIBRARY)
