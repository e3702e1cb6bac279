# Installation and the CMake/pkg-config package of lazo (docs/install.md):
#   cmake --install build/release --prefix /opt/lazo
# installs the headers (include/lazo/<core module>, include/lazo/host/{io,rotators,plot,app}), the static
# libraries lazo::core and lazo::host_{io,rotators,plot,app} (lazo::host: all four), the `lazo`
# and `lazo-board` binaries, share/lazo (data/), the man page, the bash completion,
# lib/cmake/lazo/{lazoConfig,lazoConfigVersion,lazoTargets}.cmake and lib/pkgconfig/lazo.pc.
# lazo::host's private dependencies (fmt, nlohmann_json, pugixml, toml++, libcurl, hamlib) are
# found again by lazoConfig.cmake (find_dependency), because a static library needs them at the
# consumer's link.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(lazo_core PROPERTIES EXPORT_NAME core)
set(LAZO_HOST_MODULES io rotators plot app)
set_target_properties(lazo_host PROPERTIES EXPORT_NAME host)
foreach(m ${LAZO_HOST_MODULES})
  set_target_properties(lazo_host_${m} PROPERTIES EXPORT_NAME host_${m})
endforeach()
install(TARGETS lazo_core lazo_host lazo_host_io lazo_host_rotators lazo_host_plot lazo_host_app EXPORT lazoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS lazo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lazo_cli)
# The command-line install (component lazo_cli; `cmake --install B --component lazo_cli` installs
# only this): the virtual board, the bundled data, the man page and the bash completion
# generated from the CLI definitions (host/CMakeLists.txt). tests/tools/test_install.cpp.
if(TARGET lazo-board)
  install(TARGETS lazo-board RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lazo_cli)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lazo COMPONENT lazo_cli)
install(FILES ${LAZO_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT lazo_cli)
install(FILES ${LAZO_BASH_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions COMPONENT lazo_cli)
foreach(m IN LISTS LAZO_CORE_MODULES)  # include/lazo/<module>/*.hpp, as in the source tree
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/${m}/include/lazo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
foreach(m ${LAZO_HOST_MODULES})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/host/${m}/include/lazo/host/${m} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lazo/host
    FILES_MATCHING PATTERN "*.hpp")
endforeach()

set(LAZO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lazo)
install(EXPORT lazoTargets NAMESPACE lazo:: FILE lazoTargets.cmake DESTINATION ${LAZO_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lazoConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/lazoConfig.cmake INSTALL_DESTINATION ${LAZO_CMAKE_DIR})
# 0.x: a minor version may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/lazoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/lazoConfig.cmake ${PROJECT_BINARY_DIR}/package/lazoConfigVersion.cmake
  DESTINATION ${LAZO_CMAKE_DIR})
# lazo.pc is relocatable: its prefix is found from where the file lies (${pcfiledir}).
file(RELATIVE_PATH LAZO_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(${PROJECT_SOURCE_DIR}/cmake/lazo.pc.in ${PROJECT_BINARY_DIR}/package/lazo.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/lazo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# CI: install into a scratch prefix, then build and run tests/consumer against it, with CMake
# (find_package) and with pkg-config.
add_test(NAME package.install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test -DGENERATOR=${CMAKE_GENERATOR}
          -DCXX=${CMAKE_CXX_COMPILER} -DSANITIZE=${LAZO_SANITIZE}
          -P ${PROJECT_SOURCE_DIR}/cmake/test_package.cmake)
set_tests_properties(package.install_and_consume PROPERTIES LABELS package TIMEOUT 600)
