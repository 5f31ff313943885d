cmake_minimum_required(VERSION 3.25)
project(div2a VERSION 0.1 LANGUAGES CXX)

# Debian's SystemC 2.3.4 is built for C++17: another standard fails at link time
# on sc_api_version_2_3_4_cxx201703L.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DIV2A_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DIV2A_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DIV2A_BUILD_BENCH "Build the benchmarks (never part of the test run)" ON)
# The Python module (models/python/) links the project's libraries into a shared object, so they
# are compiled position-independent; -fno-semantic-interposition keeps GCC inlining and calling
# them directly as it does without -fPIC (bench_frame: docs/performance.md).
option(DIV2A_BUILD_PYTHON "Build the Python module (pybind11, Debian's pybind11-dev)" ON)
if(DIV2A_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
# For the benchmark of tracing's cost only (scripts/bench.sh): the voxel processor's cycle loop without
# its test for a waveform; enable_tracing throws. The waveform tests need tracing.
option(DIV2A_NO_TRACING "Compile VCD tracing out of the voxel processor's cycle loop" OFF)
if(DIV2A_NO_TRACING AND DIV2A_BUILD_TESTS)
  message(FATAL_ERROR "DIV2A_NO_TRACING=ON needs DIV2A_BUILD_TESTS=OFF: the waveform tests need tracing")
endif()

# Warnings are errors for project code only (third-party headers are SYSTEM includes).
set(DIV2A_WARNINGS -Wall -Wextra -Werror)
if(DIV2A_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside libstdc++ (std::regex, used by
  # Catch2) when instrumenting; they are not in project code.
  list(APPEND DIV2A_WARNINGS -Wno-maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- Dependencies: Debian packages only (scripts/setup.sh installs them) ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)   # libsystemc-dev ships no CMake config
find_package(glm CONFIG REQUIRED)                              # libglm-dev
find_package(OpenEXR CONFIG REQUIRED)                          # libopenexr-dev (the machine's frames)
find_package(Threads REQUIRED)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)        # libpng-dev (PNG previews)

# ---- Project libraries ----
# Shared types: number formats, instruction and result records, configuration.
add_library(div2a_common
  models/common/config.cpp)
target_include_directories(div2a_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/models)
target_compile_options(div2a_common PRIVATE ${DIV2A_WARNINGS})

# Generated volumes (phantoms, random and smooth test volumes).
find_package(ZLIB REQUIRED)                                    # zlib1g-dev (.nii.gz)
add_library(div2a_volume
  models/volume/generators.cpp
  models/volume/volume_files.cpp
  models/volume/classification.cpp)
target_link_libraries(div2a_volume PUBLIC div2a_common ZLIB::ZLIB)
target_compile_options(div2a_volume PRIVATE ${DIV2A_WARNINGS})

# The golden reference: plain C++, no SystemC. Everything is compared against it.
add_library(div2a_golden
  models/golden/arithmetic.cpp
  models/golden/addressing.cpp
  models/golden/instruction_timing.cpp
  models/golden/voxel_processor_golden.cpp
  models/golden/float_reference.cpp)
target_link_libraries(div2a_golden PUBLIC div2a_common glm::glm)
target_compile_options(div2a_golden PRIVATE ${DIV2A_WARNINGS})

# The loosely-timed voxel processor (evaluation level 3, docs/scheduler.md): its records from the
# golden reference, its time from the paper's blocking formulas. The only part of the voxel
# processor that links the golden reference (test structure.cycle_exact_without_golden).
add_library(div2a_vp_loosely_timed models/voxel_processor/loosely_timed/loosely_timed.cpp)
target_link_libraries(div2a_vp_loosely_timed PUBLIC div2a_golden PkgConfig::SYSTEMC)
target_compile_options(div2a_vp_loosely_timed PRIVATE ${DIV2A_WARNINGS})

# The SystemC voxel processor: three chips, R3, eight banks, ports P0/P1. Its stages never call
# the golden reference (only the loosely-timed evaluation above does).
add_library(div2a_voxel_processor
  models/voxel_processor/address_generator/address_generator.cpp
  models/voxel_processor/voxel_interpolator/voxel_interpolator.cpp
  models/voxel_processor/segment_interpolator/segment_interpolator.cpp
  models/voxel_processor/voxel_processor.cpp
  models/voxel_processor/cycle_loop.cpp
  models/voxel_processor/per_cycle.cpp
  models/voxel_processor/tracing.cpp
  models/voxel_processor/processor_interface/processor_interface.cpp
  models/output/vcd_writer.cpp
  models/output/gtkwave_layout.cpp
  models/output/trace_events.cpp
  models/timing/memory_path.cpp)
target_link_libraries(div2a_voxel_processor PUBLIC div2a_common div2a_vp_loosely_timed PkgConfig::SYSTEMC)
target_compile_options(div2a_voxel_processor PRIVATE ${DIV2A_WARNINGS})
if(DIV2A_NO_TRACING)
  target_compile_definitions(div2a_voxel_processor PUBLIC DIV2A_NO_TRACING)
endif()

# The ray tracing processor's software (set-up, shading, compositing): shared by the machine and
# the golden renderer, as software in both.
add_library(div2a_rendering models/rendering/ray_software.cpp)
target_link_libraries(div2a_rendering PUBLIC div2a_common)
target_compile_options(div2a_rendering PRIVATE ${DIV2A_WARNINGS})

# An oracle for tests: the floating-point reference renderer. Independent of the golden reference
# and of the DSP software: it links neither (float_renderer.links_alone checks it).
add_library(div2a_float_renderer models/float_renderer/float_renderer.cpp)
target_link_libraries(div2a_float_renderer PUBLIC div2a_common glm::glm)
target_compile_options(div2a_float_renderer PRIVATE ${DIV2A_WARNINGS})

add_library(div2a_golden_renderer models/golden/golden_renderer.cpp)
target_link_libraries(div2a_golden_renderer PUBLIC div2a_golden div2a_rendering)
target_compile_options(div2a_golden_renderer PRIVATE ${DIV2A_WARNINGS})

# Frames as OpenEXR and PNG files.
add_library(div2a_output models/output/image_io.cpp)
target_link_libraries(div2a_output PUBLIC div2a_common OpenEXR::OpenEXR PkgConfig::PNG)
target_compile_options(div2a_output PRIVATE ${DIV2A_WARNINGS})

# The whole machine: image processors (ray tracing, I/O and voxel processors) in a ring,
# the central bus and the frame buffer.
add_library(div2a_machine
  models/machine/ring_link/ring_link.cpp
  models/machine/io_processor/io_processor.cpp
  models/machine/ray_tracing_processor/ray_tracing_processor.cpp
  models/machine/central_bus/central_bus.cpp
  models/machine/central_processor/central_processor.cpp
  models/machine/image_processor/image_processor.cpp
  models/machine/watchdog/watchdog.cpp
  models/machine/protocol_checker/protocol_checker.cpp
  models/machine/div2a_machine.cpp
  models/machine/machine_keys.cpp)
target_link_libraries(div2a_machine PUBLIC div2a_voxel_processor div2a_rendering)
target_compile_options(div2a_machine PRIVATE ${DIV2A_WARNINGS})

# Checks of the model's state against the golden reference (the voxel memory check): links both,
# so it lives apart from the model.
add_library(div2a_checks models/checks/memory_check.cpp)
target_link_libraries(div2a_checks PUBLIC div2a_golden div2a_voxel_processor)
target_compile_options(div2a_checks PRIVATE ${DIV2A_WARNINGS})

# Scenario files (JSON, nlohmann-json3-dev).
find_package(nlohmann_json 3 CONFIG REQUIRED)

# Parts, cost and energy of a configuration (docs/cost.md): plain C++, no SystemC.
add_library(div2a_cost
  models/cost/cost_model.cpp
  models/cost/cost_keys.cpp
  models/cost/parts.cpp
  models/cost/energy_model.cpp
  models/cost/cost_report.cpp)
target_link_libraries(div2a_cost PUBLIC div2a_common nlohmann_json::nlohmann_json)
target_compile_options(div2a_cost PRIVATE ${DIV2A_WARNINGS})

add_library(div2a_scenario models/scenario/scenario.cpp models/scenario/scenario_keys.cpp models/scenario/report.cpp)
target_link_libraries(div2a_scenario PUBLIC div2a_machine div2a_cost nlohmann_json::nlohmann_json)
target_compile_options(div2a_scenario PRIVATE ${DIV2A_WARNINGS})

# ---- The simulation API: one run of a scenario (volume, golden, machine, checks, statistics,
# outputs), sweeps, the voxel-processor check, the clocking table. Every front end calls it. ----
add_library(div2a_simulation
  models/simulation/simulation.cpp
  models/simulation/result_directory.cpp
  models/simulation/sweep.cpp
  models/simulation/slurm.cpp
  models/simulation/termination.cpp
  models/simulation/vp_check.cpp
  models/simulation/clocking.cpp
  models/simulation/load_cache.cpp)
target_link_libraries(div2a_simulation PUBLIC div2a_checks div2a_golden div2a_golden_renderer div2a_machine div2a_scenario
                      div2a_cost div2a_output div2a_voxel_processor div2a_volume)
target_compile_options(div2a_simulation PRIVATE ${DIV2A_WARNINGS})

# ---- The div2a command (main job): argument parsing (CLI11, libcli11-dev) and printing ----
find_package(CLI11 CONFIG REQUIRED)
add_executable(div2a models/cli/div2a.cpp models/common/systemc_main.cpp)
target_link_libraries(div2a PRIVATE div2a_simulation CLI11::CLI11)
target_compile_options(div2a PRIVATE ${DIV2A_WARNINGS})

# div2a_parts: the parts lists of scenarios and the one-chip against three-chip table (results/parts/).
add_executable(div2a_parts models/cost/parts_table.cpp models/common/systemc_main.cpp)
target_link_libraries(div2a_parts PRIVATE div2a_simulation)
target_compile_options(div2a_parts PRIVATE ${DIV2A_WARNINGS})

# ---- The Python module: build/python/div2a*.so, for Debian's /usr/bin/python3 ----
if(DIV2A_BUILD_PYTHON)
  if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)  # not a pyenv or venv python on the PATH
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)                       # pybind11-dev
  pybind11_add_module(div2a_python NO_EXTRAS models/python/div2a_module.cpp)
  set_target_properties(div2a_python PROPERTIES OUTPUT_NAME div2a LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(div2a_python PRIVATE div2a_simulation)
  # The project's libraries are not the module's interface: hidden, their calls to each other bind
  # inside the module instead of through the PLT (the paper's frame 2-3 % faster, as the command's).
  target_link_options(div2a_python PRIVATE -Wl,--exclude-libs,ALL)
  target_compile_definitions(div2a_python PRIVATE DIV2A_VERSION="${PROJECT_VERSION}")  # div2a.__version__
  target_compile_options(div2a_python PRIVATE ${DIV2A_WARNINGS})
  # The sensitivity studies' Python (SciPy, matplotlib) beside the module: div2a.sensitivity and
  # div2a sensitivity import it from there.
  configure_file(models/python/div2a_sensitivity.py ${CMAKE_BINARY_DIR}/python/div2a_sensitivity.py COPYONLY)
  # div2a.search's Python beside the module; `div2a search` runs it with this interpreter.
  configure_file(models/python/div2a_search.py ${CMAKE_BINARY_DIR}/python/div2a_search.py COPYONLY)
  target_compile_definitions(div2a PRIVATE DIV2A_PYTHON="${Python_EXECUTABLE}")
endif()

# ---- Benchmarks: separate targets, never registered with CTest ----
if(DIV2A_BUILD_BENCH)
  add_executable(bench_golden_throughput bench/golden_throughput.cpp)
  target_link_libraries(bench_golden_throughput PRIVATE div2a_golden div2a_volume)
  target_compile_options(bench_golden_throughput PRIVATE ${DIV2A_WARNINGS})
  add_executable(bench_vp_throughput bench/vp_throughput.cpp models/common/systemc_main.cpp)
  target_include_directories(bench_vp_throughput PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_vp_throughput PRIVATE div2a_golden div2a_voxel_processor div2a_volume)
  target_compile_options(bench_vp_throughput PRIVATE ${DIV2A_WARNINGS})
  add_executable(bench_frame bench/frame_bench.cpp models/common/systemc_main.cpp)
  target_link_libraries(bench_frame PRIVATE div2a_simulation)
  target_include_directories(bench_frame PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_frame PRIVATE DIV2A_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(bench_frame PRIVATE ${DIV2A_WARNINGS})
  # One child process per point: SystemC elaborates once per process, and peak memory only grows.
  add_executable(bench_scaling bench/scaling_bench.cpp models/common/systemc_main.cpp)
  target_include_directories(bench_scaling PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_scaling PRIVATE div2a_simulation)
  target_compile_options(bench_scaling PRIVATE ${DIV2A_WARNINGS})
endif()

# ---- Tests ----
if(DIV2A_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 CONFIG REQUIRED)                       # catch2 (v2)
  include(Catch)
  # One folder per unit, as models/ (testbench/README.md).
  add_executable(div2a_tests
    testbench/catch_sc_main.cpp
    models/common/systemc_main.cpp
    testbench/common/test_config.cpp
    testbench/common/test_systemc_link.cpp
    testbench/golden/test_ring_and_subcubes.cpp
    testbench/golden/test_replication_estimates.cpp
    testbench/golden/test_addressing.cpp
    testbench/golden/test_arithmetic.cpp
    testbench/golden/test_fixed_vs_float.cpp
    testbench/golden/test_golden_instructions.cpp
    testbench/golden/test_instruction_timing.cpp
    testbench/golden/test_golden_renderer.cpp
    testbench/voxel_processor/test_vp_bitexact.cpp
    testbench/voxel_processor/test_vp_timing.cpp
    testbench/voxel_processor/test_vp_fifos.cpp
    testbench/voxel_processor/test_vp_structure.cpp
    testbench/voxel_processor/test_vp_waveforms.cpp
    testbench/voxel_processor/test_vp_evaluation.cpp
    testbench/voxel_processor/test_lockstep_fields.cpp
    testbench/voxel_processor/test_search_stop.cpp
    testbench/voxel_processor/test_cordic_steps.cpp
    testbench/voxel_processor/address_generator/test_address_generator.cpp
    testbench/voxel_processor/voxel_interpolator/test_voxel_interpolator.cpp
    testbench/voxel_processor/segment_interpolator/test_segment_interpolator.cpp
    testbench/voxel_processor/sram_bank/test_sram_bank.cpp
    testbench/voxel_processor/r3_register/test_r3_register.cpp
    testbench/voxel_processor/processor_interface/test_vp_ports.cpp
    testbench/voxel_processor/loosely_timed/test_vp_loosely_timed.cpp
    testbench/simulation/test_load_cache.cpp
    testbench/simulation/test_simulation.cpp
    testbench/simulation/test_faults.cpp
    testbench/simulation/test_slurm.cpp
    testbench/simulation/test_sweep.cpp
    testbench/output/test_gtkwave_layout.cpp
    testbench/output/test_vcd_writer.cpp
    testbench/output/test_image_io.cpp
    testbench/timing/test_clocking.cpp
    testbench/machine/test_machine.cpp
    testbench/machine/test_decoupling.cpp
    testbench/machine/test_machine_transactions.cpp
    testbench/machine/test_targets.cpp
    testbench/machine/protocol_checker/test_protocol_checker.cpp
    testbench/machine/ring_link/test_ring_link.cpp
    testbench/machine/test_token_in_frame.cpp
    testbench/machine/central_bus/test_central_bus.cpp
    testbench/machine/io_processor/test_ring_routing.cpp
    testbench/machine/io_processor/test_io_engine.cpp
    testbench/machine/ray_tracing_processor/test_ray_tracing_processor.cpp
    testbench/machine/ray_tracing_processor/test_dsp_quantum.cpp
    testbench/machine/ray_tracing_processor/test_dsp_cost_model.cpp
    testbench/machine/ray_tracing_processor/test_dsp_memory.cpp
    testbench/machine/watchdog/test_watchdog.cpp
    testbench/volume/test_volume_files.cpp
    testbench/volume/test_classification.cpp
    testbench/scenario/test_scenario.cpp
    testbench/scenario/test_scenario_ranges.cpp
    testbench/scenario/test_scenario_keys.cpp
    testbench/scenario/test_statistics.cpp
    testbench/float_renderer/test_float_reference.cpp
    testbench/rendering/test_ray_software.cpp
    testbench/cost/test_cost.cpp
    testbench/cost/test_energy_frame.cpp)
  target_include_directories(div2a_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(div2a_tests PRIVATE DIV2A_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(div2a_tests PRIVATE div2a_simulation div2a_checks div2a_golden div2a_golden_renderer div2a_float_renderer div2a_output div2a_machine div2a_scenario div2a_voxel_processor div2a_volume Catch2::Catch2
                        div2a_c40 PkgConfig::SYSTEMC Threads::Threads)
  target_compile_options(div2a_tests PRIVATE ${DIV2A_WARNINGS})
  # --warn NoTests: a CTest entry whose name runs no test case fails instead of passing empty (a
  # test name with a ';' is two CMake list items, and each ran nothing).
  if(DIV2A_SANITIZE)
    # The per-test SystemC contexts are left to the process's end on purpose (vp_harness.hpp).
    catch_discover_tests(div2a_tests EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 600 ENVIRONMENT
                         "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/testbench/lsan.supp")
  else()
    # No unit test takes a minute here (the slowest about 25 s): one that does has gone wrong.
    catch_discover_tests(div2a_tests EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 120)
  endif()

  # The command line: bad input gives one clear line and a non-zero exit.
  add_test(NAME cli.rejects_bad_input
           COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_bad_input.sh $<TARGET_FILE:div2a>)
  # The catalogue of bad input: scenarios, --set, sweeps, NIfTI files, command lines (docs/scenarios.md).
  add_test(NAME cli.bad_input_catalogue COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_bad_input_catalogue.sh
           $<TARGET_FILE:div2a> ${CMAKE_CURRENT_SOURCE_DIR})
  # The golden renderer against the floating-point reference on the whole frames, the paper's
  # included (results/float_reference/; too slow for the suite, which takes smaller views): not a test.
  add_executable(float_reference_report testbench/float_renderer/float_reference_report.cpp models/common/systemc_main.cpp)
  target_include_directories(float_reference_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(float_reference_report PRIVATE DIV2A_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(float_reference_report PRIVATE div2a_float_renderer div2a_golden_renderer div2a_scenario div2a_volume)
  target_compile_options(float_reference_report PRIVATE ${DIV2A_WARNINGS})
  # The floating-point reference renderer links alone: no golden reference, no DSP software.
  add_executable(float_renderer_alone testbench/float_renderer/float_renderer_alone.cpp)
  target_link_libraries(float_renderer_alone PRIVATE div2a_float_renderer div2a_volume)
  target_compile_options(float_renderer_alone PRIVATE ${DIV2A_WARNINGS})
  add_test(NAME float_renderer.links_alone COMMAND float_renderer_alone)
  add_test(NAME structure.cycle_exact_without_golden COMMAND bash
           ${CMAKE_CURRENT_SOURCE_DIR}/testbench/structure_cycle_exact_without_golden.sh ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME cli.voxel_processor_check COMMAND div2a vp-check --set volume.clen=64 --set machine.p=4 --rays 64)
  add_test(NAME cli.scenario_validate COMMAND div2a validate ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/paper_machine.json)
  add_test(NAME cli.scenario_run COMMAND div2a run ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/small_test.json
           --set view.pixels=24 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_scenario)
  add_test(NAME cli.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_sweep.sh $<TARGET_FILE:div2a>
           ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME cli.outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_outputs.sh $<TARGET_FILE:div2a>
           ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME cli.determinism_and_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_determinism.sh
           $<TARGET_FILE:div2a> ${CMAKE_CURRENT_SOURCE_DIR})
  # The Python module: pytest under Debian's python3 (python3-pytest, python3-pandas).
  if(DIV2A_BUILD_PYTHON)
    add_test(NAME python.module COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/testbench/python --ignore=${CMAKE_CURRENT_SOURCE_DIR}/testbench/python/test_pareto.py
             --ignore=${CMAKE_CURRENT_SOURCE_DIR}/testbench/python/test_search.py)
    set_tests_properties(python.module PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DIV2A_BIN=$<TARGET_FILE:div2a>;DIV2A_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
    # div2a search (Optuna, Debian's python3-optuna): small searches through the div2a binary.
    add_test(NAME python.search COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/testbench/python/test_search.py)
    set_tests_properties(python.search PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DIV2A_BIN=$<TARGET_FILE:div2a>;DIV2A_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endif()
  # div2a_parts: the paper's one chip (472 signal pins, 520 with power, about 500 mm^2: too large) against three.
  add_test(NAME cli.parts_table COMMAND div2a_parts --out ${CMAKE_CURRENT_BINARY_DIR}/parts_table
           ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/paper_machine.json)
  set_tests_properties(cli.parts_table PROPERTIES PASS_REGULAR_EXPRESSION
    "paper: one chip \\(3.2\\) \\| voxel processor \\| 472 \\| 48 \\| 520 \\| 365.0 \\| 501.8 \\| 501.8 \\| \\*\\*no\\*\\*.*model: three chips \\(pin report\\) \\| address generator \\| 263 \\| 28 \\| 291 .*\\| yes")
  # scripts/pareto.py (the Pareto fronts of sweeps, docs/cost.md): needs no module, only pandas and matplotlib.
  if(EXISTS /usr/bin/python3)
    add_test(NAME python.pareto COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/testbench/python/test_pareto.py)
    set_tests_properties(python.pareto PROPERTIES TIMEOUT 120 ENVIRONMENT
      "DIV2A_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endif()
  # Every C++ file git tracks is formatted as .clang-format says (scripts/format.sh formats them).
  add_test(NAME style.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/format.sh --check)
  # div2a schema and div2a keys print the committed generated files (the declarations' own documents).
  add_test(NAME cli.schema_and_keys COMMAND bash -c "$<TARGET_FILE:div2a> schema | cmp - ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/schema.json && $<TARGET_FILE:div2a> keys | cmp - ${CMAKE_CURRENT_SOURCE_DIR}/docs/scenario-keys.md")
  # scripts/bench_compare.sh's command line (its help and refusals), without building anything.
  add_test(NAME cli.bench_compare_refusals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/bench_compare_cli.sh)
  # scenarios/schema.json against every committed scenario and the catalogue of bad input
  # (Debian's python3-jsonschema; the schema itself is held against the declarations in C++).
  if(EXISTS /usr/bin/python3)
    add_test(NAME scenario.schema COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/testbench/python/test_scenario_schema.py)
    set_tests_properties(scenario.schema PROPERTIES TIMEOUT 120 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  endif()
  # What a new user meets first: a scan without labels, validate on files, keys without effect.
  add_test(NAME cli.new_user COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_new_user.sh $<TARGET_FILE:div2a>)
  add_test(NAME cli.frame COMMAND div2a run ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/small_test.json --no-progress
           --set volume.kind=sphere --set machine.ilv=1 --set view.perspective=false --set view.pixels=32
           --out ${CMAKE_CURRENT_BINARY_DIR}/cli_frame)

  # Killed runs leave no staging directory, reruns replace the whole directory (docs/scenarios.md).
  add_test(NAME cli.kill_and_rerun COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/cli_kill_rerun.sh $<TARGET_FILE:div2a>
           ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(cli.kill_and_rerun PROPERTIES TIMEOUT 300)

  # A one-node Slurm cluster from Debian's packages (installed on demand) runs an array job, and
  # then a standard sweep, through the real sbatch (docs/scenarios.md, "Sweeps on a Slurm
  # cluster"). Exit 77 = skipped: the packages cannot be installed. Only in the plain build: the
  # sanitizer build runs the same sweep code (--points, --gather, the CSV) in cli.sweep and the
  # catalogue, and its slower points would take the cluster test past its 2 minutes for no more
  # coverage. The two cluster tests take the node's CPUs: never both at once.
  if(NOT DIV2A_SANITIZE)
    add_test(NAME slurm.one_node_cluster COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/slurm_one_node.sh
             ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_one_node)
    add_test(NAME slurm.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/testbench/slurm_sweep.sh $<TARGET_FILE:div2a>
             ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_sweep)
    set_tests_properties(slurm.one_node_cluster slurm.sweep PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS slurm
                         RESOURCE_LOCK slurm_cluster)
  endif()
endif()

# ---- The TMS320C40 instruction-set simulator (models/c40/, docs/c40.md) ----
# Its own unit: a library without SystemC, and its own test binary, so its tests build and run in
# seconds. The listings it runs are in models/machine/ray_tracing_processor/c40/ (assembled by
# scripts/c4x_assemble.sh with GNU binutils' tic4x target, scripts/c4x_toolchain.sh).
add_library(div2a_c40 models/c40/float_format.cpp models/c40/decode.cpp models/c40/simulator.cpp)
target_include_directories(div2a_c40 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/models)
target_compile_options(div2a_c40 PRIVATE ${DIV2A_WARNINGS})
if(DIV2A_BUILD_TESTS)
  add_executable(div2a_c40_tests
    testbench/c40/test_c40_main.cpp
    testbench/c40/test_c40_float.cpp
    testbench/c40/test_c40_listings.cpp
    testbench/c40/test_c40_cycles.cpp
    testbench/c40/test_c40_calibration.cpp
    testbench/c40/test_c40_shading.cpp
    testbench/c40/test_c40_message.cpp
    testbench/c40/test_c40_ray_setup.cpp
    testbench/c40/test_c40_read_record.cpp
    testbench/c40/test_c40_unpack.cpp
    testbench/c40/test_c40_poll.cpp
    testbench/c40/test_c40_memory.cpp
    testbench/c40/test_c40_dispatch.cpp
    testbench/c40/test_c40_issue.cpp
    testbench/c40/test_c40_final.cpp
    testbench/c40/test_c40_interrupt.cpp
    testbench/c40/test_c40_dma.cpp)
  target_include_directories(div2a_c40_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(div2a_c40_tests PRIVATE DIV2A_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(div2a_c40_tests PRIVATE div2a_c40 div2a_rendering Catch2::Catch2)
  target_compile_options(div2a_c40_tests PRIVATE ${DIV2A_WARNINGS})
  catch_discover_tests(div2a_c40_tests TEST_PREFIX "c40." EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 60)
endif()
