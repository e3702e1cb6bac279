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

file(GLOB LAZO_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lazo_host STATIC ${LAZO_HOST_SOURCES})
add_library(lazo::host ALIAS lazo_host)
# data/dp-age.csv compiled in (builtin_dp_age_csv, dp_age.hpp): the element-age warnings of
# every command quote its dP(age) model without a data directory to find.
set(LAZO_DP_AGE_CSV ${PROJECT_SOURCE_DIR}/data/dp-age.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${LAZO_DP_AGE_CSV})
file(READ ${LAZO_DP_AGE_CSV} LAZO_DP_AGE_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/dp_age_builtin.cpp CONTENT
  "// Generated from data/dp-age.csv by host/CMakeLists.txt.\n#include \"lazo/host/dp_age.hpp\"\nnamespace lazo::host {\nstd::string_view builtin_dp_age_csv() {\n  return R\"lazo_csv(@LAZO_DP_AGE_TEXT@)lazo_csv\";\n}\n}  // namespace lazo::host\n" @ONLY)
target_sources(lazo_host PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/dp_age_builtin.cpp)
target_include_directories(lazo_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(lazo_host PUBLIC lazo::core fmt::fmt PRIVATE nlohmann_json::nlohmann_json pugixml::pugixml
  PkgConfig::TOMLPP $<BUILD_INTERFACE:lazo_warnings>)
target_link_libraries(lazo_host PUBLIC PkgConfig::CAIRO)
# libcurl and libhamlib are opened when first needed (src/shared_library.hpp: they would cost
# every lazo process ~40 ms of loading): only their headers are used at build time, and the
# SONAME of the library found here is what is opened at run time.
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
target_include_directories(lazo_host PRIVATE $<TARGET_PROPERTY:CURL::libcurl,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:PkgConfig::HAMLIB,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(lazo_host PRIVATE LAZO_CURL_SONAME="${LAZO_CURL_SONAME}" LAZO_HAMLIB_SONAME="${LAZO_HAMLIB_SONAME}")
target_link_libraries(lazo_host PRIVATE ${CMAKE_DL_LIBS})

# The commands are a static library (not installed) that the `lazo` binary and the fuzz
# targets named fuzz_cli_* link, so a build compiles them once. main.cpp holds the command list.
file(GLOB LAZO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(FILTER LAZO_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
find_package(Threads REQUIRED)
add_library(lazo_cli STATIC ${LAZO_CLI_SOURCES})
target_link_libraries(lazo_cli PUBLIC lazo::host CLI11::CLI11 Threads::Threads PRIVATE $<BUILD_INTERFACE:lazo_warnings>)
add_executable(lazo ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
target_link_libraries(lazo PRIVATE lazo_cli $<BUILD_INTERFACE:lazo_warnings>)
set_target_properties(lazo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
