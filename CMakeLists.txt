cmake_minimum_required(VERSION 3.22)
project(trunkfes VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# No -ffast-math: results must be bit-identical whatever the thread count.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(TRUNKFES_TESTS "Build the tests" ON)
option(TRUNKFES_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(TRUNKFES_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python module (pybind11, Debian's python3): not in sanitizer builds, whose runtime the
# interpreter would have to preload.
if(TRUNKFES_SANITIZE)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(TRUNKFES_PYTHON "Build the Python module (import trunkfes) and its pytest tests" ${python_default})
# `mpirun -np N trunkfes select` (Debian's OpenMPI): the command line only; not in sanitizer builds,
# where OpenMPI's own allocations would be reported as leaks.
option(TRUNKFES_MPI "Build the command line with MPI (select split over processes)" ${python_default})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Qhull REQUIRED)  # convex hulls of the hand-force polytopes (libqhull-dev)
find_package(Simbody REQUIRED CONFIG)  # the seated model's forward dynamics (libsimbody-dev)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++)

# Warnings are errors (GCC and Clang); -DTRUNKFES_WERROR=OFF only to try a new compiler.
option(TRUNKFES_WERROR "Treat compiler warnings as errors" ON)
add_compile_options(-Wall -Wextra -Wpedantic)
if(TRUNKFES_WERROR)
  add_compile_options(-Werror)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(TRUNKFES_SANITIZE)
  # Any report is an error: UBSan aborts instead of printing and going on. -O1 and line tables
  # (-g1) are what the reports need (file:line stacks), and compile in about half the time of -O2
  # with full debug information; results do not change (no fast-math, no FMA contraction on
  # x86-64's baseline).
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -DNDEBUG")
  set(CMAKE_C_FLAGS_RELEASE "-O1 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  # GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s std::regex when instrumented (a
  # false positive in the standard library's headers): off for this build only; the release build
  # keeps it, as an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(TRUNKFES_FUZZ)
  # Coverage instrumentation for the engine; the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The library, in four layers the build enforces (each links only the layers below it); the folders
# under src/ and include/trunkfes/ are the stages, in data-flow order (see README and docs/api.md).
#   engine:  model, kinematics, geometry, statics, optimization (Eigen only)
#   io:      model files (.osim read and written), motion files (.sto), atomic files, results folders
#   seated:  posture, study, controller, dynamics, analysis, setup (toml++ for study files, OpenMP, Simbody)
#   report:  figures, study outputs, verification (PLplot, nlohmann::json)
add_library(trunkfes_engine STATIC
  src/model/units.cpp
  src/model/functions.cpp
  src/model/muscle_curves.cpp
  src/model/model.cpp
  src/kinematics/kinematics.cpp
  src/geometry/wrapping.cpp
  src/geometry/muscle_geometry.cpp
  src/statics/statics.cpp
  src/statics/passive_moments.cpp
  src/statics/muscle_analysis.cpp
  src/optimization/qp.cpp
  src/optimization/recruitment.cpp
  src/optimization/lp.cpp
)
target_include_directories(trunkfes_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(trunkfes_engine PUBLIC Eigen3::Eigen)

add_library(trunkfes_io STATIC
  src/io/osim_reader/document.cpp
  src/io/osim_reader/model.cpp
  src/io/osim_reader/joints.cpp
  src/io/osim_reader/forces.cpp
  src/io/osim_writer.cpp
  src/io/storage.cpp
  src/io/atomic_file.cpp
  src/io/results_folder.cpp
  src/io/machine.cpp
)
target_link_libraries(trunkfes_io PUBLIC trunkfes_engine PRIVATE pugixml::pugixml)

# Files compiled into a library as std::string_view accessors (cmake/embed_files.cmake): NAMES and
# FILES pair up; HEADER declares the accessors.
function(trunkfes_embed_files output header names files comment)
  list(JOIN names "," names_arg)
  list(JOIN files "," files_arg)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DHEADER=${header} -DNAMES=${names_arg} -DFILES=${files_arg}
            -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${files} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "${comment}"
    VERBATIM)
endfunction()

# The built-in model and reference study, compiled in (include/trunkfes/setup/builtin.hpp).
trunkfes_embed_files(${CMAKE_BINARY_DIR}/generated/builtin_files.cpp trunkfes/setup/builtin.hpp
  "builtin_seated_model_osim;builtin_reference_study_toml"
  "${CMAKE_SOURCE_DIR}/models/seated_trunk_hip.osim;${CMAKE_SOURCE_DIR}/studies/reference.toml"
  "Embedding the built-in model and reference study")
# The interactive report's page scripts and the Plotly.js bundle it draws with
# (include/trunkfes/report/report_assets.hpp; third_party/plotly/VENDORED.md).
trunkfes_embed_files(${CMAKE_BINARY_DIR}/generated/report_assets.cpp trunkfes/report/report_assets.hpp
  "report_page_js;report_page_css;report_posture_signs_svg;plotly_bundle_js;plotly_license_text"
  "${CMAKE_SOURCE_DIR}/src/report/web/report.js;${CMAKE_SOURCE_DIR}/src/report/web/report.css;${CMAKE_SOURCE_DIR}/src/report/web/posture_signs.svg;${CMAKE_SOURCE_DIR}/third_party/plotly/plotly-cartesian.min.js;${CMAKE_SOURCE_DIR}/third_party/plotly/LICENSE"
  "Embedding the report's scripts and Plotly.js")
# The posture controller's runtime (runtime/): dependency-free C99 for a stimulator's
# firmware, built here as firmware builds it (-std=c99, the warnings above, as errors); the seated
# layer's controller stage checks tables through it, and export-controller ships its sources.
add_library(trunkfes_controller_runtime STATIC runtime/trunkfes_controller.c)
set_target_properties(trunkfes_controller_runtime PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                      POSITION_INDEPENDENT_CODE ON EXPORT_NAME controller_runtime)
target_include_directories(trunkfes_controller_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/runtime>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(trunkfes_controller_runtime PRIVATE m)

# Simbody 3.7's headers do not compile as C++20 (ambiguous reversed operator== in its index
# types): the one file that includes them (src/dynamics/simbody_tree.cpp, behind a plain
# interface) is C++17; its objects go into the seated layer.
add_library(trunkfes_dynamics OBJECT src/dynamics/simbody_tree.cpp)
set_target_properties(trunkfes_dynamics PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
# Debian builds Simbody without NDEBUG, and its State's layout depends on it (StateImpl.h): the
# file that includes its headers must see them as the library was built.
target_compile_options(trunkfes_dynamics PRIVATE -UNDEBUG)
target_link_libraries(trunkfes_dynamics PRIVATE Eigen3::Eigen SimTKsimbody SimTKmath SimTKcommon)

add_library(trunkfes_seated STATIC
  ${CMAKE_BINARY_DIR}/generated/builtin_files.cpp
  src/posture/posture.cpp
  src/study/seated_statics.cpp
  src/study/study_settings.cpp
  src/study/strength_profile.cpp
  src/study/study.cpp
  src/study/mirror.cpp
  src/controller/controller.cpp
  src/dynamics/seated_dynamics.cpp
  src/dynamics/scenario.cpp
  src/dynamics/closed_loop.cpp
  src/analysis/select.cpp
  src/analysis/hand_force.cpp
  src/analysis/robustness.cpp
  src/analysis/calibration.cpp
  src/setup/study_file.cpp
  src/setup/scenario_file.cpp
  src/setup/study_run.cpp
  $<TARGET_OBJECTS:trunkfes_dynamics>
)
target_link_libraries(trunkfes_seated PUBLIC trunkfes_engine trunkfes_controller_runtime PRIVATE OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus Qhull::qhull_r
                      SimTKsimbody SimTKmath SimTKcommon)

# The controller runtime's sources, copied beside every exported table (trunkfes/report/controller_runtime.hpp).
trunkfes_embed_files(${CMAKE_BINARY_DIR}/generated/controller_runtime.cpp trunkfes/report/controller_runtime.hpp
  "controller_runtime_header;controller_runtime_source"
  "${CMAKE_SOURCE_DIR}/runtime/trunkfes_controller.h;${CMAKE_SOURCE_DIR}/runtime/trunkfes_controller.c"
  "Embedding the controller runtime")
add_library(trunkfes_report STATIC
  ${CMAKE_BINARY_DIR}/generated/report_assets.cpp
  ${CMAKE_BINARY_DIR}/generated/controller_runtime.cpp
  src/report/controller_outputs.cpp
  src/report/simulation_outputs.cpp
  src/report/plot.cpp
  src/report/study_outputs.cpp
  src/report/interactive_report.cpp
  src/report/select_outputs.cpp
  src/report/criteria_outputs.cpp
  src/report/hand_force_outputs.cpp
  src/report/robustness_outputs.cpp
  src/report/calibration_outputs.cpp
  src/report/html.cpp
  src/verification/verification.cpp
  src/verification/headline.cpp
)
target_link_libraries(trunkfes_report PUBLIC trunkfes_seated trunkfes_io PRIVATE PkgConfig::PLPLOT nlohmann_json::nlohmann_json)
target_compile_definitions(trunkfes_report PRIVATE TRUNKFES_VERSION="${PROJECT_VERSION}")

# The libraries also go into the Python module (a shared object): position-independent code.
set_target_properties(trunkfes_engine trunkfes_io trunkfes_seated trunkfes_report PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Everything, for the command line, the tests and the fuzz targets.
add_library(trunkfes_core INTERFACE)
target_link_libraries(trunkfes_core INTERFACE trunkfes_report trunkfes_seated trunkfes_io trunkfes_engine)

# IPOPT as the reference QP solver (tests and bench only; the study does not use it).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(trunkfes_ipopt_reference STATIC src/optimization/ipopt_reference.cpp)
target_link_libraries(trunkfes_ipopt_reference PUBLIC trunkfes_core PRIVATE PkgConfig::IPOPT)

add_executable(trunkfes
  src/cli/main.cpp
  src/cli/inspect.cpp
  src/cli/muscle_analysis.cpp
  src/cli/bench.cpp
  src/cli/verify.cpp
  src/cli/posture.cpp
  src/cli/study.cpp
  src/cli/select.cpp
  src/cli/robustness.cpp
  src/cli/calibrate.cpp
  src/cli/processes.cpp
  src/cli/run_size.cpp
  src/cli/track.cpp
  src/cli/export_model.cpp
  src/cli/export_controller.cpp
  src/cli/simulate.cpp
)
target_include_directories(trunkfes PRIVATE src)
# One translation unit for the command line: each command's file is small, and CLI11 (header-only)
# with the library's headers is most of what each would compile (about a fifth of the CI build).
# scripts/tidy.sh configures a build without it, for the files' own compile commands.
option(TRUNKFES_UNITY_CLI "Compile the command line as one translation unit" ON)
if(TRUNKFES_UNITY_CLI)
  set_target_properties(trunkfes PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
endif()
target_link_libraries(trunkfes PRIVATE trunkfes_core trunkfes_ipopt_reference CLI11::CLI11 nlohmann_json::nlohmann_json benchmark::benchmark)
# Where the binary finds the reference study when none is given: PREFIX/share/trunkfes once
# installed; the checkout while it runs from this build tree.
target_compile_definitions(trunkfes PRIVATE TRUNKFES_VERSION="${PROJECT_VERSION}"
                           TRUNKFES_DATA_SUBDIR="${CMAKE_INSTALL_DATADIR}/trunkfes"
                           TRUNKFES_BUILD_TREE="${CMAKE_BINARY_DIR}" TRUNKFES_SOURCE_TREE="${CMAKE_SOURCE_DIR}")
if(TRUNKFES_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C interface only (the C++ bindings are deprecated)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(trunkfes PRIVATE MPI::MPI_CXX)
  target_compile_definitions(trunkfes PRIVATE TRUNKFES_HAVE_MPI)
endif()

# The installed package: the four layers' static libraries, the public headers and the
# command line, with trunkfesConfig.cmake so that an outside project can
#   find_package(trunkfes) ... target_link_libraries(app PRIVATE trunkfes::trunkfes)
# (or a single layer: trunkfes::engine, trunkfes::io, trunkfes::seated, trunkfes::report).
set_target_properties(trunkfes_engine PROPERTIES EXPORT_NAME engine)
set_target_properties(trunkfes_io PROPERTIES EXPORT_NAME io)
set_target_properties(trunkfes_seated PROPERTIES EXPORT_NAME seated)
set_target_properties(trunkfes_report PROPERTIES EXPORT_NAME report)
set_target_properties(trunkfes_core PROPERTIES EXPORT_NAME trunkfes)
install(TARGETS trunkfes_engine trunkfes_io trunkfes_seated trunkfes_report trunkfes_core trunkfes_controller_runtime
        EXPORT trunkfesTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS trunkfes RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/trunkfes DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES runtime/trunkfes_controller.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The model and the studies (the reference study, its scenarios and motions): what the installed
# binary runs when no study is given, with the relative paths the studies use (../models/).
install(DIRECTORY models studies DESTINATION ${CMAKE_INSTALL_DATADIR}/trunkfes)
set(trunkfes_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/trunkfes)
install(EXPORT trunkfesTargets NAMESPACE trunkfes:: DESTINATION ${trunkfes_cmake_dir})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/trunkfesConfig.cmake.in ${CMAKE_BINARY_DIR}/trunkfesConfig.cmake
                              INSTALL_DESTINATION ${trunkfes_cmake_dir})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/trunkfesConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/trunkfesConfig.cmake ${CMAKE_BINARY_DIR}/trunkfesConfigVersion.cmake
        DESTINATION ${trunkfes_cmake_dir})

# `import trunkfes`: build/python/trunkfes.*.so, for Debian's /usr/bin/python3 (whose
# numpy and pytest come from apt), unless -DPython_EXECUTABLE names another interpreter.
if(TRUNKFES_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  pybind11_add_module(trunkfes_python NO_EXTRAS python/trunkfes_module.cpp python/bind_model.cpp python/bind_storage.cpp
                    python/bind_seated.cpp python/bind_analysis.cpp python/bind_dynamics.cpp)  # no LTO: plain flags, as every other target
  # The package trunkfes: its Python files (python/trunkfes/) and the compiled trunkfes._trunkfes,
  # laid out in build/python/trunkfes/ as they are installed (PYTHONPATH=build/python imports it).
  set(trunkfes_python_package ${CMAKE_BINARY_DIR}/python/trunkfes)
  set_target_properties(trunkfes_python PROPERTIES OUTPUT_NAME _trunkfes LIBRARY_OUTPUT_DIRECTORY ${trunkfes_python_package})
  target_link_libraries(trunkfes_python PRIVATE trunkfes_core)
  # Cast errors name the Python and C++ types (what a user needs to fix the value).
  target_compile_definitions(trunkfes_python PRIVATE TRUNKFES_VERSION="${PROJECT_VERSION}" PYBIND11_DETAILED_ERROR_MESSAGES)
  set(trunkfes_python_files __init__.py __init__.pyi py.typed)
  foreach(f ${trunkfes_python_files})
    configure_file(python/trunkfes/${f} ${trunkfes_python_package}/${f} COPYONLY)
  endforeach()
  # `cmake --install`: into the site-packages of the interpreter built for, under the prefix, where
  # that interpreter looks (a virtual environment's own, or Debian's /usr/local/lib/python3.X/
  # dist-packages for PREFIX=/usr/local); cmake/install_python.cmake says where, and what to add to
  # PYTHONPATH when no folder the interpreter searches is under the prefix. -DTRUNKFES_PYTHON_INSTALL_DIR
  # (relative to the prefix) chooses the folder.
  set(TRUNKFES_PYTHON_INSTALL_DIR "" CACHE STRING "Where cmake --install puts the Python package, relative to the prefix (empty: ask the interpreter)")
  install(CODE "set(TRUNKFES_PYTHON \"${Python_EXECUTABLE}\")
    set(TRUNKFES_PYTHON_INSTALL_DIR \"${TRUNKFES_PYTHON_INSTALL_DIR}\")
    set(TRUNKFES_PYTHON_FILES \"$<TARGET_FILE:trunkfes_python>;${trunkfes_python_package}/__init__.py;${trunkfes_python_package}/__init__.pyi;${trunkfes_python_package}/py.typed\")"
    COMPONENT python)
  install(SCRIPT cmake/install_python.cmake COMPONENT python)
endif()

# Developer tool: regenerates models/seated_trunk_hip.osim from ../shared (see models/seated_trunk_hip.md).
add_executable(make_seated_model tools/make_seated_model.cpp)
target_link_libraries(make_seated_model PRIVATE trunkfes_core)

if(TRUNKFES_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_library(GLPK_LIBRARY glpk REQUIRED)
  add_executable(trunkfes_tests
    tests/test_functions.cpp
    tests/test_muscle_curves.cpp
    tests/test_kinematics.cpp
    tests/test_wrapping.cpp
    tests/test_osim_reader.cpp
    tests/test_storage.cpp
    tests/test_reference_models.cpp
    tests/test_statics.cpp
    tests/test_cli.cpp
    tests/test_run_sizes.cpp
    tests/test_seated_model.cpp
    tests/test_verification.cpp
    tests/test_qp.cpp
    tests/test_recruitment.cpp
    tests/test_lp.cpp
    tests/test_study.cpp
    tests/test_calibration.cpp
    tests/test_docs.cpp
    tests/test_report_writers.cpp
    tests/test_seated_configuration.cpp
    tests/test_osim_writer.cpp
    tests/test_errors.cpp
    tests/test_muscle_geometry.cpp
    tests/test_allocations.cpp
    tests/test_select.cpp
    tests/test_hand_force.cpp
    tests/test_robustness.cpp
    tests/test_controller.cpp
    tests/test_dynamics.cpp
    tests/test_closed_loop.cpp
  )
  # GLPK: the independent LP solver the tests check solve_lp's and the QP's verdicts against.
  target_link_libraries(trunkfes_tests PRIVATE trunkfes_core GTest::gtest_main nlohmann_json::nlohmann_json trunkfes_ipopt_reference
                                               ${GLPK_LIBRARY})
  target_compile_definitions(trunkfes_tests PRIVATE
    TRUNKFES_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    TRUNKFES_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    TRUNKFES_CLI="$<TARGET_FILE:trunkfes>"
    TRUNKFES_GENERATOR="$<TARGET_FILE:make_seated_model>"
    TRUNKFES_MODELS_DIR="${CMAKE_SOURCE_DIR}/models"
    TRUNKFES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(trunkfes_tests trunkfes make_seated_model)
  # The layers' include rules (cmake/check_layers.cmake): no stage includes one above it.
  add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake)
  set_tests_properties(layers PROPERTIES LABELS unit)
  # The installed CMake package, used by an outside project (not in sanitizer builds: the
  # consumer is built as a user would, without the sanitizer runtime the libraries then need).
  if(NOT TRUNKFES_SANITIZE)
    add_test(NAME package_consumer
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                     -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_SOURCE_DIR}/cmake/test_package.cmake)
    set_tests_properties(package_consumer PROPERTIES TIMEOUT 600 LABELS integration COST 500)
  endif()
  # The Python module's tests (pytest, Debian's), against the command line's own outputs.
  if(TRUNKFES_PYTHON)
    add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/python/tests)
    set_tests_properties(python PROPERTIES TIMEOUT 600 LABELS integration ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TRUNKFES_CLI=$<TARGET_FILE:trunkfes>;TRUNKFES_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endif()
  # The package installed by pip and by cmake --install, each into a fresh virtual environment
  # (cmake/test_python_package.cmake; a CMake build of its own for pip: minutes).
  if(TRUNKFES_PYTHON)
    add_test(NAME python_package
             COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPYTHON=${Python_EXECUTABLE}
                     -DWORK=${CMAKE_BINARY_DIR}/python-package-test -P ${CMAKE_SOURCE_DIR}/cmake/test_python_package.cmake)
    # COST: started first, so that its build overlaps the other tests (ctest runs costly tests first).
    set_tests_properties(python_package PROPERTIES TIMEOUT 1800 LABELS integration COST 1000)
  endif()
  # The interactive report in headless Chromium (tests/report/test_report.py; Debian chromium,
  # chromium-driver, python3-selenium): skipped, saying so, when they are absent, except under
  # CI=true. Its screenshot: build/report_screenshot.png.
  if(TRUNKFES_PYTHON)
    add_test(NAME report_browser COMMAND ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/report)
    set_tests_properties(report_browser PROPERTIES TIMEOUT 600 LABELS integration ENVIRONMENT
      "TRUNKFES_CLI=$<TARGET_FILE:trunkfes>;TRUNKFES_SOURCE_DIR=${CMAKE_SOURCE_DIR};TRUNKFES_REPORT_SCREENSHOT=${CMAKE_BINARY_DIR}/report_screenshot.png;PYTHONDONTWRITEBYTECODE=1"
      SKIP_REGULAR_EXPRESSION "the browser test is skipped")
  endif()
  # select and study under mpirun -np 2 write the bytes one process writes (cmake/test_mpi.cmake).
  if(TRUNKFES_MPI)
    add_test(NAME mpi
             COMMAND ${CMAKE_COMMAND} -DTRUNKFES=$<TARGET_FILE:trunkfes> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                     -DSTUDY=${CMAKE_SOURCE_DIR}/tests/data/select_coarse.toml -DWORK=${CMAKE_BINARY_DIR}/mpi_test
                     -P ${CMAKE_SOURCE_DIR}/cmake/test_mpi.cmake)
    set_tests_properties(mpi PROPERTIES TIMEOUT 600 LABELS integration)
  endif()
  # An exported table and the runtime it ships, compiled as strict C99 and run (cmake/test_controller_c99.cmake).
  add_test(NAME controller_c99
           COMMAND ${CMAKE_COMMAND} -DTRUNKFES=$<TARGET_FILE:trunkfes> -DCC=${CMAKE_C_COMPILER}
                   -DSTUDY=${CMAKE_SOURCE_DIR}/studies/reference.toml -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DWORK=${CMAKE_BINARY_DIR}/controller_c99_test -P ${CMAKE_SOURCE_DIR}/cmake/test_controller_c99.cmake)
  set_tests_properties(controller_c99 PROPERTIES LABELS integration)
  # Labels: `unit`, the suites that call the library; `integration`, those that run the command
  # line (Cli.*) and the tests above (package, Python, browser, MPI, C99). The sanitizer build
  # leaves out what exercises no memory of its own, as it leaves out the package install, Python
  # and the browser: the bench (speed figures of code the unit tests run) and the results folder
  # killed by signals at each phase (the file system's part; the study it interrupts runs under the
  # sanitizer in Cli.StudyWritesTheResultsFolder).
  # Suites whose tests share what one process computes once (the verification report) or are each
  # a moment's work (the bad-input cases) run as one ctest test each: a process of its own per
  # test would recompute the report 25 times (6 s each under the sanitizers).
  include(GoogleTest)
  gtest_discover_tests(trunkfes_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-Cli.*:Verification.*:Cases/*" PROPERTIES LABELS unit)
  add_test(NAME Verification COMMAND trunkfes_tests --gtest_filter=Verification.*)
  add_test(NAME Cases COMMAND trunkfes_tests --gtest_filter=Cases/*-Cases/CliBadInput.*)
  add_test(NAME Cases/CliBadInput COMMAND trunkfes_tests --gtest_filter=Cases/CliBadInput.*)
  set_tests_properties(Verification Cases PROPERTIES LABELS unit)
  set_tests_properties(Cases/CliBadInput PROPERTIES LABELS integration)
  set(cli_filter "Cli.*")
  if(TRUNKFES_SANITIZE)
    set(cli_filter "Cli.*-Cli.BenchReportsTimesAtOneRepetition:Cli.ResultsFolderIsCompleteOrAbsent")
  endif()
  gtest_discover_tests(trunkfes_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${cli_filter}" PROPERTIES LABELS integration)
  # The long QP test: label `long`, left out of the default run (scripts/test.sh runs
  # `ctest -LE long`); `ctest -L long -j 2` runs its two halves side by side.
  foreach(shard 0 1)
    add_test(NAME qp_long_shard_${shard}
             COMMAND trunkfes_tests --gtest_also_run_disabled_tests --gtest_filter=QpSolverLong.*)
    set_tests_properties(qp_long_shard_${shard} PROPERTIES LABELS long TIMEOUT 14400
                         ENVIRONMENT
                         "TRUNKFES_QP_SHARDS=2;TRUNKFES_QP_SHARD=${shard};TRUNKFES_QP_SUMMARY=${CMAKE_BINARY_DIR}/qp_long_shard_${shard}.txt")
  endforeach()
endif()

if(TRUNKFES_FUZZ)
  add_executable(fuzz_osim_reader fuzz/fuzz_osim_reader.cpp)
  target_link_options(fuzz_osim_reader PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_osim_reader PRIVATE trunkfes_core)
  add_executable(fuzz_study_file fuzz/fuzz_study_file.cpp)
  target_link_options(fuzz_study_file PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_study_file PRIVATE trunkfes_core)
  add_executable(fuzz_storage_reader fuzz/fuzz_storage_reader.cpp)
  target_link_options(fuzz_storage_reader PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_storage_reader PRIVATE trunkfes_core)
  add_executable(fuzz_scenario_file fuzz/fuzz_scenario_file.cpp)
  target_link_options(fuzz_scenario_file PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_scenario_file PRIVATE trunkfes_core)
endif()
