# QEMU checks of the Cortex-M3 build of core: the same numerics program
# (numerics.cpp) built for the host and for Cortex-M3, run on qemu-system-arm -M mps2-an385
# with semihosting, outputs compared (compare.cpp). Registered only when qemu-system-arm and
# arm-none-eabi-g++ exist; skipped under the sanitizers (the target code is what is tested).
# The Cortex-M3 images are built by the cortex-m3 preset (tests/qemu/target, on the core the
# STM32 images use, compiled once): `make cross` or scripts/run-tests before these tests;
# without the images each test fails naming them.
find_program(LAZO_QEMU_ARM qemu-system-arm)
find_program(LAZO_ARM_GXX arm-none-eabi-g++)
if(NOT LAZO_QEMU_ARM OR NOT LAZO_ARM_GXX OR LAZO_SANITIZE)
  message(STATUS "lazo: QEMU Cortex-M3 checks OFF (qemu-system-arm: ${LAZO_QEMU_ARM}, arm-none-eabi-g++: ${LAZO_ARM_GXX})")
  return()
endif()
message(STATUS "lazo: QEMU Cortex-M3 checks ON (${LAZO_QEMU_ARM})")

set(LAZO_QEMU_IMAGE_DIR ${CMAKE_SOURCE_DIR}/build/cortex-m3/tests/qemu/target CACHE PATH
    "Where the cortex-m3 preset builds the QEMU images (tests/qemu/target)")
set(target_bin ${LAZO_QEMU_IMAGE_DIR})
set(LAZO_QEMU_IMAGE ${target_bin}/lazo_numerics_m3.elf)

add_executable(lazo_numerics_host numerics.cpp io_host.cpp)
target_link_libraries(lazo_numerics_host PRIVATE lazo::core lazo_warnings)
add_executable(lazo_qemu_compare compare.cpp)
target_link_libraries(lazo_qemu_compare PRIVATE lazo_warnings)
add_dependencies(lazo_reference_tests lazo_numerics_host lazo_qemu_compare)

set(work ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${work})  # qemu.plan_setup writes there first, whatever the test order
set(common -DHOST=$<TARGET_FILE:lazo_numerics_host> -DQEMU=${LAZO_QEMU_ARM}
           -DIMAGE=${LAZO_QEMU_IMAGE} -DCOMPARE=$<TARGET_FILE:lazo_qemu_compare> -DWORK=${work})

# SGP4 on Vallado's verification set as Debian's python3-sgp4 ships it.
find_file(LAZO_SGP4_VER_TLE SGP4-VER.TLE PATHS /usr/lib/python3/dist-packages/sgp4 NO_DEFAULT_PATH)
if(LAZO_SGP4_VER_TLE)
  add_test(NAME qemu.sgp4_vallado
    COMMAND ${CMAKE_COMMAND} -DMODE=sgp4 -DINPUT=${LAZO_SGP4_VER_TLE} ${common}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
  set_tests_properties(qemu.sgp4_vallado PROPERTIES TIMEOUT 600 LABELS qemu)
else()
  message(STATUS "lazo: qemu.sgp4_vallado OFF (no SGP4-VER.TLE: install python3-sgp4)")
endif()

# az/el of the ISS reference pass (data/reference.tle, San Martin).
add_test(NAME qemu.azel_reference_pass
  COMMAND ${CMAKE_COMMAND} -DMODE=azel -DINPUT=${CMAKE_SOURCE_DIR}/data/reference.tle ${common}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.azel_reference_pass PROPERTIES TIMEOUT 300 LABELS qemu)

# On-board planning (onboard.hpp) of the reference pass: pass, keyframes, windows and plan
# bytes identical on the host and on Cortex-M3.
add_test(NAME qemu.onboard_reference_pass
  COMMAND ${CMAKE_COMMAND} -DMODE=onboard -DINPUT=${CMAKE_SOURCE_DIR}/data/reference.tle ${common}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.onboard_reference_pass PROPERTIES TIMEOUT 600 LABELS qemu)

# The executor on the native plan `lazo plan` makes of the reference pass (1 s keyframes).
add_test(NAME qemu.plan_setup
  COMMAND $<TARGET_FILE:lazo> plan --elements ${CMAKE_SOURCE_DIR}/data/reference.tle --sat iss
          --station -34.587353,-58.520116,25 --pass-at 2022-08-22T19:45:00Z
          --mount ${CMAKE_SOURCE_DIR}/data/mounts.toml --dut1 -0.0214 --dt-ms 1000
          -o ${work}/iss.lzp)
set_tests_properties(qemu.plan_setup PROPERTIES FIXTURES_SETUP qemu_plan LABELS qemu)
add_test(NAME qemu.executor_reference_plan
  COMMAND ${CMAKE_COMMAND} -DMODE=exec -DINPUT=${work}/iss.lzp ${common}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.executor_reference_plan PROPERTIES TIMEOUT 600 LABELS qemu
  FIXTURES_REQUIRED qemu_plan)

# The image's return value is QEMU's exit status (SYS_EXIT_EXTENDED): 3 and 0 round-trip.
add_test(NAME qemu.exit_status_propagates
  COMMAND ${CMAKE_COMMAND} -DMODE=exit -DQEMU=${LAZO_QEMU_ARM} -DIMAGE=${LAZO_QEMU_IMAGE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.exit_status_propagates PROPERTIES TIMEOUT 60 LABELS qemu)

# Instructions per near-earth SGP4 propagation and per az/el sample, counted under
# -icount: printed (ctest -V -R qemu.instruction_count), not asserted against a target.
add_test(NAME qemu.instruction_count
  COMMAND ${CMAKE_COMMAND} -DMODE=count -DINPUT=${CMAKE_SOURCE_DIR}/data/reference.tle
          -DQEMU=${LAZO_QEMU_ARM} -DIMAGE=${LAZO_QEMU_IMAGE} -DWORK=${work}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.instruction_count PROPERTIES TIMEOUT 120 LABELS qemu)

# The STM32F103CB tracker's stack (measured, not guessed): the deepest main-loop
# stack of Tracker<QemuBoard, StmCbMemory> through a whole elements-mode session under QEMU
# (tracker_stack.cpp: painted stack), plus, statically from the STM32 board sources' call graph
# (-fstack-usage -fcallgraph-info), the deepest Stm32Board method and the worst interrupt nesting
# (one handler per priority level + the exception frame). Fails when the sum exceeds the CB
# image's stack reserve. Numbers: ctest --test-dir build/release -L qemu -R qemu.cb_tracker_stack -V
# The reserve as the cortex-m3 build sets it (firmware/boards/stm32f103/CMakeLists.txt; that
# build is another CMake tree, so its default is read from the file, not duplicated here).
file(STRINGS ${CMAKE_SOURCE_DIR}/firmware/boards/stm32f103/CMakeLists.txt cb_stack_line
     REGEX "^set\\(LAZO_STM32_TRACKER_CB_STACK_BYTES [0-9]+ ")
if(NOT cb_stack_line MATCHES "LAZO_STM32_TRACKER_CB_STACK_BYTES ([0-9]+) ")
  message(FATAL_ERROR "no LAZO_STM32_TRACKER_CB_STACK_BYTES default in firmware/boards/stm32f103/CMakeLists.txt")
endif()
set(cb_stack_reserve ${CMAKE_MATCH_1})
add_test(NAME qemu.cb_tracker_stack
  COMMAND ${CMAKE_COMMAND} -DMODE=stack -DQEMU=${LAZO_QEMU_ARM}
          -DIMAGE=${target_bin}/lazo_tracker_stack_m3.elf
          -DSU_DIR=${target_bin}/CMakeFiles/lazo_stm32_isr_su.dir
          -DLIMIT=${cb_stack_reserve} -DWORK=${work}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set_tests_properties(qemu.cb_tracker_stack PROPERTIES TIMEOUT 120 LABELS qemu)
