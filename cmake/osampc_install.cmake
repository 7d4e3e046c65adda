# `cmake --install` of the C library: the headers of the core and the
# baselines, their static libraries, a CMake package (find_package(osampc)
# gives osampc::core and osampc::baselines) and pkg-config files (osampc,
# osampc-baselines). The real type of the build (OSA_SINGLE: float, else
# double) travels with it: as the OSA_SINGLE compile definition of
# osampc::core, as its OSAMPC_REAL property and osampc_REAL in the package,
# and in the pkg-config Cflags. The simulator and the Python library are not
# installed (the wheel carries the latter). Included by the root CMakeLists.txt.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The version is the Python package's (src/osampc/__init__.py), written once.
file(STRINGS ${PROJECT_SOURCE_DIR}/src/osampc/__init__.py osampc_version_line
     REGEX "^__version__ = \"[0-9.]+\"")
string(REGEX REPLACE "^__version__ = \"([0-9.]+)\".*" "\\1" OSAMPC_VERSION "${osampc_version_line}")
if(NOT OSAMPC_VERSION)
  message(FATAL_ERROR "no __version__ in src/osampc/__init__.py")
endif()

if(OSA_SINGLE)
  set(OSAMPC_REAL float)
  set(OSAMPC_PC_CFLAGS " -DOSA_SINGLE")
else()
  set(OSAMPC_REAL double)
  set(OSAMPC_PC_CFLAGS "")
endif()

set_target_properties(osampc_core PROPERTIES EXPORT_NAME core
  OSAMPC_REAL ${OSAMPC_REAL} EXPORT_PROPERTIES OSAMPC_REAL)
set_target_properties(osampc_baselines PROPERTIES EXPORT_NAME baselines)

install(TARGETS osampc_core osampc_baselines EXPORT osampc-targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/osampc
                  ${PROJECT_SOURCE_DIR}/baselines/include/osampc
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(osampc_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/osampc)
install(EXPORT osampc-targets NAMESPACE osampc:: DESTINATION ${osampc_cmake_dir})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/osampcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/osampcConfig.cmake INSTALL_DESTINATION ${osampc_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/osampcConfigVersion.cmake
  VERSION ${OSAMPC_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/osampcConfig.cmake ${PROJECT_BINARY_DIR}/osampcConfigVersion.cmake
        DESTINATION ${osampc_cmake_dir})

# pkg-config: the prefix is found from the .pc file's own place, so that
# `cmake --install --prefix DIR` to any DIR gives working files.
set(osampc_pc_dir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH OSAMPC_PC_TO_PREFIX /prefix/${osampc_pc_dir} /prefix)
foreach(pc osampc osampc-baselines)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/${pc}.pc.in ${PROJECT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/${pc}.pc DESTINATION ${osampc_pc_dir})
endforeach()
