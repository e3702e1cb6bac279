find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<dir>/test_*.cpp and tests/<dir>/<module>/test_*.cpp is one GoogleTest program. The extended tier (tests/extended)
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

# How ctest sees a GoogleTest program. By default one ctest entry per program (a long one split
# into shards, below): every case of a program in one process, which under the sanitizers
# saves a ~0.2 s start per case and the build-time listing of the cases. ctest -R then selects
# programs ("core.sgp4" is tests/core/sgp4/test_sgp4.cpp); one case: the program with --gtest_filter
# (build/release/tests/core_test_sgp4 --gtest_filter='Sgp4.*'), or configure with
# -DLAZO_CTEST_PER_CASE=ON for one entry per case (gtest_discover_tests). Either way the
# DISABLED_ cases run too, as gtest_discover_tests runs them.
option(LAZO_CTEST_PER_CASE "One ctest entry per GoogleTest case instead of per program" OFF)
# Programs split into shards (GTEST_TOTAL_SHARDS: every case in exactly one shard), so that
# ctest -j 2 overlaps their halves instead of waiting for one long process, with the seconds a
# shard takes under ASan + UBSan as COST: ctest starts the highest COST first, so the long ones
# overlap the short ones instead of forming a tail (a fresh clone has no timing history).
# host_test_decimal_format (~3.3 million fmt comparisons, all of them in the release step, a
# tenth under ASan + UBSan) is started early so that it runs beside the rest.
# Programs not listed: one shard, COST 1.
set(LAZO_TEST_SHARDS
  tools_test_bad_input=4:60 tools_test_cli_track=2:60 tools_test_cli_simulate=2:40 tools_test_cli_plan=2:20
  firmware_test_board_e2e=2:30 firmware_test_legacy=1:30 firmware_test_labosat_boundary=2:40
  firmware_test_board_elements=1:20 firmware_test_easycomm_board=1:30 firmware_test_board_cli=2:30
  firmware_test_board_gps=1:20 extended_test_simulate_truth=1:20 host_test_align_targets=2:120
  host_test_decimal_format=1:30 firmware_test_align_operator=3:1)
# Programs that run in real time and mostly wait (the scripted operator of lazo align waits for
# stars to drift across the wires: minutes a case at little CPU): labelled realtime, so that
# scripts/run-tests runs them beside the rest of the suite instead of in its two slots.
set(LAZO_REALTIME_TESTS firmware_test_align_operator)

# What the release step of CI builds and runs (scripts/run-tests): the tests whose results are
# about the optimized reference build -- core numerics, the extended accuracy tier, the QEMU
# host-vs-Cortex-M3 comparisons and the installed package. The CLI, host and firmware test
# programs run under the sanitizers instead.
add_custom_target(lazo_reference_tests)
add_dependencies(lazo_reference_tests lazo)
# What `make check` builds and runs: the core and host unit tests and the in-process CLI table
# (tests/tools/test_bad_input.cpp), with lazo for the table's real-process cases.
add_custom_target(lazo_check_tests)
add_dependencies(lazo_check_tests lazo)
# The paths the tests use (tests/test_paths.hpp: LAZO_SOURCE_DIR, LAZO_CLI, LAZO_BOARD, ...), in
# this one object instead of in every test's compile definitions, so that a test object carries
# no path of the checkout and a clone at another path hits the ccache for it.
add_library(lazo_test_paths STATIC test_paths.cpp)
if(TARGET lazo-board)
  set(LAZO_TEST_BOARD "$<TARGET_FILE:lazo-board>")
else()
  set(LAZO_TEST_BOARD "")
endif()
target_compile_definitions(lazo_test_paths PRIVATE
  LAZO_PATH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LAZO_PATH_BINARY_DIR="${CMAKE_BINARY_DIR}"
  LAZO_PATH_CLI="$<TARGET_FILE:lazo>"
  LAZO_PATH_BOARD="${LAZO_TEST_BOARD}"
  LAZO_PATH_DATA_DIR="${LAZO_DATA_DIR}"
  LAZO_PATH_PYTHON="${LAZO_SYSTEM_PYTHON}")
target_link_libraries(lazo_test_paths PRIVATE lazo_warnings)
foreach(dir ${LAZO_TEST_DIRS})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*/test_*.cpp)  # tests/core/<module>/
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    set(target ${dir}_${name})
    add_executable(${target} ${src})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(${target} PRIVATE "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.hpp")
    target_link_libraries(${target} PRIVATE lazo_test_paths)
    # Core tests link only the core: a change in host/ does not relink them.
    if(dir STREQUAL "core")
      target_link_libraries(${target} PRIVATE lazo::core GTest::gtest GTest::gtest_main lazo_warnings)
    else()
      target_link_libraries(${target} PRIVATE lazo::host GTest::gtest GTest::gtest_main lazo_warnings)
      add_dependencies(${target} lazo)
    endif()
    if(target STREQUAL "tools_test_visibility")
      # Calls the lighting/magnitude functions of the commands directly (host/app pass_select.hpp).
      target_link_libraries(${target} PRIVATE lazo_host_app)
    endif()
    if(target STREQUAL "tools_test_bad_input")
      # Runs its table in-process through lazo::cli::run (tools/cli_in_process.hpp).
      target_link_libraries(${target} PRIVATE lazo_cli)
    endif()
    if(dir STREQUAL "firmware")
      target_link_libraries(${target} PRIVATE lazo_virtual_board)
      add_dependencies(${target} lazo-board)
    endif()
    set(shards 1)
    set(cost 1)
    foreach(entry ${LAZO_TEST_SHARDS})
      if(entry MATCHES "^${target}=([0-9]+):([0-9]+)$")
        set(shards ${CMAKE_MATCH_1})
        set(cost ${CMAKE_MATCH_2})
      endif()
    endforeach()
    set(labels ${dir})
    set(timeout 1500)
    if(target IN_LIST LAZO_REALTIME_TESTS)
      list(APPEND labels realtime)
      set(timeout 1800)
    endif()
    if(LAZO_CTEST_PER_CASE)
      gtest_discover_tests(${target} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 60
        PROPERTIES LABELS "${labels}" COST ${cost} TIMEOUT ${timeout})
    else()
      string(REGEX REPLACE "^test_" "" short ${name})  # tests/core/sgp4/test_sgp4.cpp: core.sgp4
      if(shards EQUAL 1)
        add_test(NAME ${dir}.${short} COMMAND ${target} --gtest_brief=1 --gtest_also_run_disabled_tests)
        set_tests_properties(${dir}.${short} PROPERTIES LABELS "${labels}" COST ${cost}
          TIMEOUT ${timeout})
      else()
        math(EXPR last "${shards} - 1")
        foreach(k RANGE ${last})
          math(EXPR n "${k} + 1")
          add_test(NAME ${dir}.${short}.${n}of${shards} COMMAND ${target} --gtest_brief=1 --gtest_also_run_disabled_tests)
          set_tests_properties(${dir}.${short}.${n}of${shards} PROPERTIES LABELS "${labels}"
            COST ${cost} TIMEOUT ${timeout} ENVIRONMENT "GTEST_TOTAL_SHARDS=${shards};GTEST_SHARD_INDEX=${k}")
        endforeach()
      endif()
    endif()
    if(dir STREQUAL "core" OR dir STREQUAL "host" OR target STREQUAL "tools_test_bad_input")
      add_dependencies(lazo_check_tests ${target})
    endif()
    # host_test_decimal_format's draws are numerics (put_fixed against fmt): all of them in the
    # release step, a tenth under the sanitizers.
    if(dir STREQUAL "core" OR dir STREQUAL "extended" OR target STREQUAL "host_test_decimal_format")
      add_dependencies(lazo_reference_tests ${target})
    endif()
  endforeach()
endforeach()

# The command-line install: tests/tools/test_install.cpp installs component lazo_cli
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

# Layering (docs/architecture.md): the module table agrees with core/CMakeLists.txt and with
# every #include of the core; the checker refuses each kind of violation; and a target that
# links only the `time` module cannot include a header further down the flow.
add_test(NAME core.layering COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-layering)
add_test(NAME core.layering_checker_refuses_violations
  COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-layering --self-test)
add_library(lazo_layering_probe OBJECT EXCLUDE_FROM_ALL core/layering/probe.cpp)
target_link_libraries(lazo_layering_probe PRIVATE lazo_core_time)
lazo_core_options(lazo_layering_probe)
add_test(NAME core.layering_upward_include_fails_to_compile
  COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-layering
          --probe ${CMAKE_BINARY_DIR}/compile_commands.json)
# The bundled star catalog (core/astro/src/star_catalog_data.cpp) is what its generator writes
# from stellarium-data (scripts/bootstrap installs it); skipped (77) without the package.
add_test(NAME core.star_catalog_regenerates
  COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/gen_star_catalog.py --check)
set_tests_properties(core.star_catalog_regenerates PROPERTIES LABELS core SKIP_RETURN_CODE 77)
set_tests_properties(core.layering core.layering_checker_refuses_violations
  core.layering_upward_include_fails_to_compile PROPERTIES LABELS core)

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
add_dependencies(lazo_check_tests lazo_freestanding_canary)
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

# The house style (docs/style.md): comments say why, not history (scripts/check-comments); the
# C/C++ files are formatted by .clang-format (scripts/check-format, clang-format 14: `make
# format` fixes it); no function but SGP4's equation lists over 120 lines
# (scripts/function-lengths). Each checker must also report its bad sample (tests/tools/style/).
if(LAZO_SYSTEM_PYTHON)
  set(LAZO_STYLE ${CMAKE_CURRENT_SOURCE_DIR}/tools/style)
  add_test(NAME style.comments COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-comments
    --source ${CMAKE_SOURCE_DIR})
  add_test(NAME style.comments_detects_bad COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-comments
    --source ${CMAKE_SOURCE_DIR} tests/tools/style/bad_comments.cpp tests/tools/style/bad_comments.cmake)
  set_tests_properties(style.comments_detects_bad PROPERTIES
    PASS_REGULAR_EXPRESSION "bad_comments\\.cpp:4: an issue reference \\(\"issue 3\"\\).*bad_comments\\.cpp:6: a \"#N\" reference \\(\"#14\"\\).*bad_comments\\.cpp:8: an issue reference \\(\"issues 5\"\\).*bad_comments\\.cpp:9: a dated run \\(\"measured 2026-12-14\"\\).*bad_comments\\.cpp:11: a dated run \\(\"2026-12-14: 3\\.2 s\"\\).*bad_comments\\.cpp:13: the history of the work \\(\"last round\"\\).*bad_comments\\.cmake:2: an issue reference \\(\"Issue #9\"\\).*bad_comments\\.cmake:2: a \"#N\" reference \\(\"#9\"\\).*bad_comments\\.cmake:3: a dated run \\(\"smoke of 2026-12-13\"\\).*9 problems in comments")
  add_test(NAME style.comments_passes_good COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-comments
    --source ${CMAKE_SOURCE_DIR} tests/tools/style/good_comments.cpp)
  set_tests_properties(style.comments_passes_good PROPERTIES PASS_REGULAR_EXPRESSION "^1 files: comments clean")

  add_test(NAME style.function_length COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/function-lengths
    --check --source ${CMAKE_SOURCE_DIR})
  add_test(NAME style.function_length_scanner COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/function-lengths
    --selftest ${LAZO_STYLE}/function_lengths_sample.hpp)

  find_program(LAZO_CLANG_FORMAT NAMES clang-format-14)
  if(LAZO_CLANG_FORMAT)
    add_test(NAME style.format COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-format
      --source ${CMAKE_SOURCE_DIR} -j 2)
    add_test(NAME style.format_detects_unformatted COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-format
      --source ${CMAKE_SOURCE_DIR} tests/tools/style/unformatted.cpp)
    set_tests_properties(style.format_detects_unformatted PROPERTIES
      PASS_REGULAR_EXPRESSION "tests/tools/style/unformatted\\.cpp: [0-9]+ lines not formatted.*1 of 1 files not formatted")
    add_test(NAME style.format_passes_formatted COMMAND ${LAZO_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-format
      --source ${CMAKE_SOURCE_DIR} tests/tools/style/formatted.cpp)
    set_tests_properties(style.format_passes_formatted PROPERTIES PASS_REGULAR_EXPRESSION "^1 files formatted")
  else()
    message(STATUS "lazo: style.format not registered (no clang-format-14; scripts/bootstrap installs it)")
  endif()
  set_tests_properties(style.comments style.comments_detects_bad style.comments_passes_good
    style.function_length style.function_length_scanner PROPERTIES LABELS style)
  if(LAZO_CLANG_FORMAT)
    set_tests_properties(style.format style.format_detects_unformatted style.format_passes_formatted
      PROPERTIES LABELS style)
  endif()
endif()
