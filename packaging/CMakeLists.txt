# Installing ffrig (`cmake --install build --prefix DIR`), its CMake package (find_package(ffrig))
# and its Debian packages (`cpack -G DEB` in build/):
#   ffrig      the programs, the launcher (ffrig-rig), the default config, the plot script and
#              the Java types jar for lcm-spy
#   ffrig-dev  the libraries, their headers, the generated LCM type headers, the CMake package
#   python3-ffrig  the Python module `ffrig` (python/), in lib/python3/dist-packages
#   ffrig-dbgsym, python3-ffrig-dbgsym  the debug symbols of the (stripped) programs and module
# An installed program finds its data relative to itself (config/include/ffrig/install_layout.hpp).
include(CMakePackageConfigHelpers)

set(programs ffrig-plant ffrig-controller ffrig-logger ffrig-tuner ffrig-session ffrig-study
             ffrig-status ffrig-report ffrig-config ffrig-key ffrig-import ffrig-export
             ffrig-lcm-pingpong)
install(TARGETS ${programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# The libraries a lab's own program links (a bridge to a real stage, say): the mathematics, the
# config file, the processes' shared LCM glue and the message types.
set(cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/ffrig)
install(TARGETS ffrig_core ffrig_config ffrig_fastpath ffrig_engine ffrig_rig ffrig_lcmtypes ffrig_warnings
        EXPORT ffrigTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir core/include/ffrig config/include/ffrig fastpath/include/ffrig engine/include/ffrig
            rig/include/ffrig)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT dev)
endforeach()
install(EXPORT ffrigTargets NAMESPACE ffrig:: DESTINATION ${cmake_dir} COMPONENT dev)
configure_package_config_file(ffrigConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ffrigConfig.cmake
                              INSTALL_DESTINATION ${cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ffrigConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ffrigConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ffrigConfigVersion.cmake
        DESTINATION ${cmake_dir} COMPONENT dev)

# ---- Debian packages -------------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ffrig)
set(CPACK_PACKAGE_VENDOR "ffrig")
set(CPACK_PACKAGE_CONTACT "ffrig maintainers <ffrig@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "lab rig for data-driven iterative feedforward tuning of motion systems over LCM")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
if(TARGET ffrig_python)
  list(APPEND CPACK_COMPONENTS_ALL python)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The programs are built with -g (RelWithDebInfo) and link the libraries statically: unstripped,
# the ffrig package was 178 MB. They are packaged stripped, their debug symbols split off into
# ffrig-dbgsym (and python3-ffrig-dbgsym), .ddeb files beside the .deb ones (install them to
# debug a packaged program: gdb finds them by build id under /usr/lib/debug/.build-id). The
# static archives are ffrig-dev's alone (the install() rules above: COMPONENT dev).
set(CPACK_DEBIAN_RUNTIME_DEBUGINFO_PACKAGE ON)
set(CPACK_DEBIAN_PYTHON_DEBUGINFO_PACKAGE ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Shared libraries by dpkg-shlibdeps; what the launcher, the figures and lcm-spy run on by name.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME ffrig)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS
    "python3 (>= 3.11), python3-matplotlib, python3-numpy, python3-jsonschema, plplot-driver-cairo, liblcm-bin, liblcm-java, default-jre-headless | java17-runtime-headless, libjchart2d-java, libcommons-io-java, iproute2")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "xvfb, x11-apps, imagemagick")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME ffrig-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "ffrig (= ${PROJECT_VERSION}), liblcm-dev, libeigen3-dev, libfmt-dev, libtomlplusplus-dev, nlohmann-json3-dev, libsodium-dev, pkg-config")
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
# The module is built for one Python minor version (its ABI tag is in the file name); it reads
# the default config from the ffrig package's share/ffrig.
set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-ffrig)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
get_property(ffrig_python_min GLOBAL PROPERTY FFRIG_PYTHON_VERSION)      # e.g. 3.11
get_property(ffrig_python_max GLOBAL PROPERTY FFRIG_PYTHON_NEXT_VERSION) # e.g. 3.12
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS
    "ffrig (= ${PROJECT_VERSION}), python3 (>= ${ffrig_python_min}), python3 (<< ${ffrig_python_max}), python3-numpy, python3-distributed, python3-matplotlib")
set(CPACK_DEBIAN_PYTHON_PACKAGE_SHLIBDEPS ON)
include(CPack)
