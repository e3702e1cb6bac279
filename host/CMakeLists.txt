# lazo::host — everything that touches the world (files, formats, network, CLI).
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(pugixml REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(CURL REQUIRED)
pkg_check_modules(HAMLIB REQUIRED IMPORTED_TARGET hamlib)

# The host is four libraries and the commands on top, each seeing only what it may use:
#   lazo_host_io        files and formats (TLE/OMM, config, EOP, ephemerides, labosat-v1 files),
#                       CelesTrak, transports and the board link; errors, times as text  (core)
#   lazo_host_rotators  Hamlib in-process and rotctld rotator drivers                     (io, core)
#   lazo_host_plot      figures on cairo: pages, x-y and sky panels                       (io, core)
#   lazo_host_app       what the commands do: load elements and the observer, select a
#                       pass, the sky track, plan for a rotator, simulate, element age,
#                       dP(age), figures; never CLI11                                   (io, rotators, plot, core)
#   lazo_cli (cli/)     options -> app -> print                                          (app and below)
# lazo_host_module(NAME DEPS ...) builds host/NAME/*.cpp with the include root host/NAME/include
# (headers lazo/host/NAME/*.hpp) and its dependencies' roots only: an include of a module above
# it does not compile (host.layering_* tests below). lazo::host is all four, for tests and users.
function(lazo_host_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(lazo_host_${name} STATIC ${srcs})
  add_library(lazo::host_${name} ALIAS lazo_host_${name})
  target_include_directories(lazo_host_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(lazo_host_${name} PUBLIC ${M_DEPS} PRIVATE $<BUILD_INTERFACE:lazo_warnings>)
endfunction()

lazo_host_module(io DEPS lazo::core fmt::fmt)
target_link_libraries(lazo_host_io PRIVATE nlohmann_json::nlohmann_json pugixml::pugixml PkgConfig::TOMLPP)
lazo_host_module(rotators DEPS lazo_host_io lazo::core)
lazo_host_module(plot DEPS lazo_host_io lazo::core)
# Public: the tests read the PNGs back with cairo (tests/tools/png_check.hpp).
target_link_libraries(lazo_host_plot PUBLIC PkgConfig::CAIRO)
lazo_host_module(app DEPS lazo_host_io lazo_host_rotators lazo_host_plot lazo::core)

add_library(lazo_host INTERFACE)
add_library(lazo::host ALIAS lazo_host)
target_link_libraries(lazo_host INTERFACE lazo_host_app lazo_host_plot lazo_host_rotators lazo_host_io)

# data/dp-age.csv compiled in (builtin_dp_age_csv, app/dp_age.hpp): the element-age warnings of
# every command quote its dP(age) model without a data directory to find.
set(LAZO_DP_AGE_CSV ${PROJECT_SOURCE_DIR}/data/dp-age.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${LAZO_DP_AGE_CSV})
file(READ ${LAZO_DP_AGE_CSV} LAZO_DP_AGE_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/dp_age_builtin.cpp CONTENT
  "// Generated from data/dp-age.csv by host/CMakeLists.txt.\n#include \"lazo/host/app/dp_age.hpp\"\nnamespace lazo::host {\nstd::string_view builtin_dp_age_csv() {\n  return R\"lazo_csv(@LAZO_DP_AGE_TEXT@)lazo_csv\";\n}\n}  // namespace lazo::host\n" @ONLY)
target_sources(lazo_host_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/dp_age_builtin.cpp)

# libcurl (io: celestrak) and libhamlib (rotators: hamlib) are opened when first needed
# (lazo/host/io/shared_library.hpp: they would cost every lazo process ~40 ms of loading): only
# their headers are used at build time, and the SONAME of the library found here is what is
# opened at run time.
function(lazo_soname out lib)
  get_filename_component(real "${lib}" REALPATH)
  execute_process(COMMAND ${CMAKE_READELF} -d "${real}" OUTPUT_VARIABLE dyn RESULT_VARIABLE rc)
  string(REGEX MATCH "Library soname: \\[([^]]+)\\]" m "${dyn}")
  if(NOT rc EQUAL 0 OR NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "lazo: cannot read the SONAME of ${lib}")
  endif()
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
list(GET CURL_LIBRARIES 0 LAZO_CURL_LIBRARY)
lazo_soname(LAZO_CURL_SONAME "${LAZO_CURL_LIBRARY}")
find_library(LAZO_HAMLIB_LIBRARY NAMES hamlib HINTS ${HAMLIB_LIBRARY_DIRS} REQUIRED)
lazo_soname(LAZO_HAMLIB_SONAME "${LAZO_HAMLIB_LIBRARY}")
message(STATUS "lazo: opens ${LAZO_CURL_SONAME} and ${LAZO_HAMLIB_SONAME} when needed")
target_include_directories(lazo_host_io PRIVATE $<TARGET_PROPERTY:CURL::libcurl,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(lazo_host_io PRIVATE LAZO_CURL_SONAME="${LAZO_CURL_SONAME}")
target_link_libraries(lazo_host_io PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(lazo_host_rotators PRIVATE $<TARGET_PROPERTY:PkgConfig::HAMLIB,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(lazo_host_rotators PRIVATE LAZO_HAMLIB_SONAME="${LAZO_HAMLIB_SONAME}")

# The commands are a static library (not installed) that the `lazo` binary and the fuzz
# targets named fuzz_cli_* link, so a build compiles them once. main.cpp holds the command list
# and the command line as a function (run.hpp), which the tests call in-process.
file(GLOB LAZO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(FILTER LAZO_CLI_SOURCES EXCLUDE REGEX "/process_main\\.cpp$")
find_package(Threads REQUIRED)
add_library(lazo_cli STATIC ${LAZO_CLI_SOURCES})
target_link_libraries(lazo_cli PUBLIC lazo_host_app CLI11::CLI11 Threads::Threads PRIVATE $<BUILD_INTERFACE:lazo_warnings>)
add_executable(lazo ${CMAKE_CURRENT_SOURCE_DIR}/cli/process_main.cpp)
target_link_libraries(lazo PRIVATE lazo_cli $<BUILD_INTERFACE:lazo_warnings>)
set_target_properties(lazo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The man page and the bash completion, generated by the lazo just built from its own command
# definitions (`lazo --generate man|bash-completion`, cli/generate.cpp): they cannot disagree
# with --help. Installed by cmake/LazoPackage.cmake.
set(LAZO_MAN_PAGE ${CMAKE_BINARY_DIR}/share/man/man1/lazo.1)
set(LAZO_BASH_COMPLETION ${CMAKE_BINARY_DIR}/share/bash-completion/completions/lazo)
add_custom_command(OUTPUT ${LAZO_MAN_PAGE} ${LAZO_BASH_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -DLAZO=$<TARGET_FILE:lazo> -DWHAT=man -DOUT=${LAZO_MAN_PAGE}
          -P ${PROJECT_SOURCE_DIR}/cmake/lazo_generate.cmake
  COMMAND ${CMAKE_COMMAND} -DLAZO=$<TARGET_FILE:lazo> -DWHAT=bash-completion -DOUT=${LAZO_BASH_COMPLETION}
          -P ${PROJECT_SOURCE_DIR}/cmake/lazo_generate.cmake
  DEPENDS lazo ${PROJECT_SOURCE_DIR}/cmake/lazo_generate.cmake
  COMMENT "Generating the lazo man page and bash completion from the CLI definitions" VERBATIM)
add_custom_target(lazo_generated_docs ALL DEPENDS ${LAZO_MAN_PAGE} ${LAZO_BASH_COMPLETION})
set(LAZO_MAN_PAGE ${LAZO_MAN_PAGE} PARENT_SCOPE)
set(LAZO_BASH_COMPLETION ${LAZO_BASH_COMPLETION} PARENT_SCOPE)

# host.layering_*: a module's sources are compiled with its own include root and its
# dependencies' only. For each module, one file including a header of every module it may use
# compiles (host.layering_<m>_sees_its_dependencies), and a header of each module it may not use
# is not found (host.layering_<m>_sees_no_<n>): the include folders of the target itself, as its
# sources get them (INCLUDE_DIRECTORIES, transitive over its links).
set(LAZO_HOST_LAYER_HEADER_io errors)
set(LAZO_HOST_LAYER_HEADER_rotators rotator)
set(LAZO_HOST_LAYER_HEADER_plot plot)
set(LAZO_HOST_LAYER_HEADER_app simulate)
set(LAZO_HOST_LAYER_DEPS_io "")
set(LAZO_HOST_LAYER_DEPS_rotators io)
set(LAZO_HOST_LAYER_DEPS_plot io)
set(LAZO_HOST_LAYER_DEPS_app io rotators plot)
set(probe_dir ${CMAKE_CURRENT_BINARY_DIR}/layering)
foreach(m io rotators plot app)
  set(flags -std=c++2b -fsyntax-only "-I$<JOIN:$<FILTER:$<TARGET_PROPERTY:lazo_host_${m},INCLUDE_DIRECTORIES>,EXCLUDE,^/usr/include$>,$<SEMICOLON>-I>")
  set(allowed "")
  foreach(d ${m} ${LAZO_HOST_LAYER_DEPS_${m}})
    string(APPEND allowed "#include \"lazo/host/${d}/${LAZO_HOST_LAYER_HEADER_${d}}.hpp\"\n")
  endforeach()
  file(CONFIGURE OUTPUT ${probe_dir}/${m}_allowed.cpp CONTENT "${allowed}")
  add_test(NAME host.layering_${m}_sees_its_dependencies
    COMMAND ${CMAKE_CXX_COMPILER} ${flags} ${probe_dir}/${m}_allowed.cpp COMMAND_EXPAND_LISTS)
  set_tests_properties(host.layering_${m}_sees_its_dependencies PROPERTIES LABELS host)
  foreach(n io rotators plot app)
    if(n STREQUAL m OR n IN_LIST LAZO_HOST_LAYER_DEPS_${m})
      continue()
    endif()
    set(h lazo/host/${n}/${LAZO_HOST_LAYER_HEADER_${n}}.hpp)
    file(CONFIGURE OUTPUT ${probe_dir}/${m}_includes_${n}.cpp CONTENT "#include \"${h}\"\n")
    add_test(NAME host.layering_${m}_sees_no_${n}
      COMMAND ${CMAKE_CXX_COMPILER} ${flags} ${probe_dir}/${m}_includes_${n}.cpp COMMAND_EXPAND_LISTS)
    string(REPLACE "." "\\." h_re "${h}")
    set_tests_properties(host.layering_${m}_sees_no_${n} PROPERTIES LABELS host
      PASS_REGULAR_EXPRESSION "${h_re}(: No such file|' file not found)")
  endforeach()
endforeach()
