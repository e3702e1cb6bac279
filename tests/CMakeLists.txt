find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<dir>/test_*.cpp is one GoogleTest program. The extended tier (tests/extended)
# needs the real data in LAZO_DATA_DIR and is registered only when that folder exists.
if(DEFINED ENV{LAZO_DATA_DIR})
  set(LAZO_DATA_DIR "$ENV{LAZO_DATA_DIR}")
endif()
get_filename_component(LAZO_DATA_DIR "${LAZO_DATA_DIR}" ABSOLUTE)
set(LAZO_TEST_DIRS core host tools)
if(TARGET lazo_virtual_board)
  list(APPEND LAZO_TEST_DIRS firmware)
endif()
if(EXISTS "${LAZO_DATA_DIR}")
  message(STATUS "lazo: extended test tier ON (data: ${LAZO_DATA_DIR})")
  list(APPEND LAZO_TEST_DIRS extended)
else()
  message(STATUS "lazo: extended test tier OFF (no ${LAZO_DATA_DIR})")
endif()

find_program(LAZO_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# The programs whose tests run for many seconds of wall time (real-time rotator runs, board
# processes paced against the clock): ctest -j starts the highest COST first, so they overlap
# the short ones instead of forming a tail (a fresh clone has no timing history).
set(LAZO_LONG_TEST_PROGRAMS tools_test_cli_track firmware_test_board_e2e firmware_test_legacy firmware_test_labosat_boundary
  firmware_test_board_elements firmware_test_easycomm_board firmware_test_board_cli firmware_test_board_gps
  tools_test_cli_simulate)

# What the release step of CI builds and runs (scripts/run-tests): the tests whose results are
# about the optimized reference build -- core numerics, the extended accuracy tier, the QEMU
# host-vs-Cortex-M3 comparisons and the installed package. The CLI, host and firmware test
# programs run under the sanitizers instead.
add_custom_target(lazo_reference_tests)
add_dependencies(lazo_reference_tests lazo)
foreach(dir ${LAZO_TEST_DIRS})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    set(target ${dir}_${name})
    add_executable(${target} ${src})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE lazo::host GTest::gtest GTest::gtest_main lazo_warnings)
    target_compile_definitions(${target} PRIVATE
      LAZO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      LAZO_BINARY_DIR="${CMAKE_BINARY_DIR}"
      LAZO_CLI="$<TARGET_FILE:lazo>"
      LAZO_DATA_DIR="${LAZO_DATA_DIR}"
      LAZO_PYTHON="${LAZO_SYSTEM_PYTHON}")
    add_dependencies(${target} lazo)
    if(target STREQUAL "tools_test_visibility")
      # Calls the lighting/magnitude functions of the commands directly (host/app pass_select.hpp).
      target_link_libraries(${target} PRIVATE lazo_host_app)
    endif()
    if(dir STREQUAL "firmware")
      target_link_libraries(${target} PRIVATE lazo_virtual_board)
      target_compile_definitions(${target} PRIVATE LAZO_BOARD="$<TARGET_FILE:lazo-board>")
      add_dependencies(${target} lazo-board)
    endif()
    set(cost 1)
    if(target IN_LIST LAZO_LONG_TEST_PROGRAMS)
      set(cost 1000)
    endif()
    gtest_discover_tests(${target} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${dir} COST ${cost})
    if(dir STREQUAL "core" OR dir STREQUAL "extended")
      add_dependencies(lazo_reference_tests ${target})
    endif()
  endforeach()
endforeach()

# The command-line install (issue 15): tests/tools/test_install.cpp installs component lazo_cli
# into a scratch prefix, so the virtual board and the generated man page and completion must be
# built first.
if(TARGET tools_test_install)
  target_compile_definitions(tools_test_install PRIVATE LAZO_CMAKE_COMMAND="${CMAKE_COMMAND}"
    LAZO_HAS_BOARD=$<BOOL:$<TARGET_EXISTS:lazo-board>>)
  add_dependencies(tools_test_install lazo_generated_docs)
  if(TARGET lazo-board)
    add_dependencies(tools_test_install lazo-board)
  endif()
endif()
# package.install_and_consume (a reference test, run by scripts/run-tests after building only
# lazo_reference_tests) installs everything too: the board and the generated docs come with it.
add_dependencies(lazo_reference_tests lazo_generated_docs)
if(TARGET lazo-board)
  add_dependencies(lazo_reference_tests lazo-board)
endif()

# Freestanding proof: lazo::core must reference no heap, exception, RTTI or stdio symbol.
add_test(NAME core.freestanding_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:lazo_core>
          -P ${CMAKE_SOURCE_DIR}/cmake/check_freestanding.cmake)

# ... and the check itself must fail on an archive that does allocate.
add_library(lazo_freestanding_canary STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tools/freestanding_canary.cpp)
add_test(NAME core.freestanding_check_detects_heap
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:lazo_freestanding_canary>
          -P ${CMAKE_SOURCE_DIR}/cmake/check_freestanding.cmake)
set_tests_properties(core.freestanding_check_detects_heap PROPERTIES WILL_FAIL TRUE)
add_dependencies(lazo_reference_tests lazo_freestanding_canary)
add_subdirectory(qemu)

# The firmware app library obeys the same rules as the core (it links into the STM32 image).
if(TARGET lazo_fw_app)
  add_test(NAME firmware.freestanding_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:lazo_fw_app>
            -P ${CMAKE_SOURCE_DIR}/cmake/check_freestanding.cmake)
endif()

# docs/examples.md: every command example of README.md and docs/*.md is run (lazo and lazo-board
# of this build, a temporary folder and HOME) and its output compared with the text; the
# checker itself must report a drifted digit and an unmarked example (tests/tools/doc_examples/).
# docs.links: the docs link only to files the repository has (scripts/check-doc-links).
if(LAZO_SYSTEM_PYTHON AND TARGET lazo-board)
  set(LAZO_DOC_EXAMPLES ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/doc-examples --check
      --bin $<TARGET_FILE_DIR:lazo> --source ${CMAKE_SOURCE_DIR})
  add_test(NAME docs.examples COMMAND ${LAZO_DOC_EXAMPLES})
  set_tests_properties(docs.examples PROPERTIES LABELS docs COST 1000 TIMEOUT 900)
  add_test(NAME docs.examples_detects_drift
    COMMAND ${LAZO_DOC_EXAMPLES} ${CMAKE_CURRENT_SOURCE_DIR}/tools/doc_examples/drift.md)
  set_tests_properties(docs.examples_detects_drift PROPERTIES LABELS docs
    PASS_REGULAR_EXPRESSION "drift\\.md:[0-9]+ \\(expected, in the doc\\).*-25544,ISS \\(ZARYA\\),2022-08-22T19:42:11\\.194Z,347\\.811.*\\+25544,ISS \\(ZARYA\\),2022-08-22T19:42:11\\.194Z,347\\.838.*; 2 failures")
  add_test(NAME docs.examples_detects_unmarked
    COMMAND ${LAZO_DOC_EXAMPLES} ${CMAKE_CURRENT_SOURCE_DIR}/tools/doc_examples/unmarked.md)
  set_tests_properties(docs.examples_detects_unmarked PROPERTIES LABELS docs
    PASS_REGULAR_EXPRESSION "unmarked\\.md:5: a block with a lazo command and no <!-- example --> marker.*unmarked\\.md:12: not-run needs reason.*; 2 failures")
  add_test(NAME docs.examples_update_keeps_masks
    COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/doc_examples/update_roundtrip.sh ${LAZO_SYSTEM_PYTHON}
            ${CMAKE_SOURCE_DIR} $<TARGET_FILE_DIR:lazo>)
  set_tests_properties(docs.examples_update_keeps_masks PROPERTIES LABELS docs)
endif()
if(LAZO_SYSTEM_PYTHON)
  add_test(NAME docs.links COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-doc-links
    --source ${CMAKE_SOURCE_DIR})
  set_tests_properties(docs.links PROPERTIES LABELS docs)
  add_test(NAME docs.links_detects_outside COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-doc-links
    --source ${CMAKE_SOURCE_DIR} tests/tools/doc_examples/links.md)
  set_tests_properties(docs.links_detects_outside PROPERTIES LABELS docs
    PASS_REGULAR_EXPRESSION "links\\.md:3: link to \\.\\./\\.\\./\\.\\./\\.\\./shared/docs/x\\.md leaves the repository.*links\\.md:4: link to \\.\\./\\.\\./\\.\\./docs/nothing\\.md: no such file.*links\\.md:5: names a document outside.*links\\.md:6: `docs/missing\\.md`: no such file.*5 problems")
endif()
