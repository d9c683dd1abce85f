# The installed package: installs this build into a fresh prefix, configures and builds
# tests/package_consumer against it with find_package(trunkfes), runs it, and checks that it
# prints the maximum hand load the installed `trunkfes posture` prints, and writes its figure.
# -DBUILD_DIR=... -DSOURCE_DIR=... -DGENERATOR=...
set(work ${BUILD_DIR}/package-test)
file(REMOVE_RECURSE ${work})
file(MAKE_DIRECTORY ${work})
function(run)
  # From a folder outside the checkout: the installed binary must need nothing of it.
  execute_process(COMMAND ${ARGV} WORKING_DIRECTORY ${work} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
  set(run_errors "${err}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${work}/prefix)
foreach(f include/trunkfes/study/seated_statics.hpp bin/trunkfes share/trunkfes/models/seated_trunk_hip.osim
          share/trunkfes/studies/reference.toml share/trunkfes/studies/scenarios/reach.toml)
  if(NOT EXISTS ${work}/prefix/${f})
    message(FATAL_ERROR "the install lacks ${f}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package_consumer -B ${work}/build -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${work}/prefix)
run(${CMAKE_COMMAND} --build ${work}/build)
run(${work}/build/consumer ${work}/out)
set(consumer_output "${run_output}")
if(NOT EXISTS ${work}/out/max_load.png OR NOT EXISTS ${work}/out/max_load.svg)
  message(FATAL_ERROR "the consumer wrote no figure into ${work}/out")
endif()
# No study given: the installed binary runs the reference study installed beside it.
run(${work}/prefix/bin/trunkfes posture --case 8 --pitch 20 --roll 0)
if(NOT run_errors MATCHES "the reference study, ${work}/prefix/share/trunkfes/studies/reference.toml")
  message(FATAL_ERROR "the installed posture did not use the installed reference study:\n${run_errors}")
endif()
string(REGEX MATCH "maximum hand load: [0-9.e+-]+ N" cli_load "${run_output}")
string(REGEX MATCH "maximum hand load: [0-9.e+-]+ N" consumer_load "${consumer_output}")
if(cli_load STREQUAL "" OR NOT cli_load STREQUAL consumer_load)
  message(FATAL_ERROR "the consumer printed '${consumer_load}', the installed CLI '${cli_load}'")
endif()
message(STATUS "installed package: the consumer and the CLI agree: ${consumer_load}")
run(${work}/prefix/bin/trunkfes study --cases 8 --threads 2 --quiet -o installed_study)
if(NOT EXISTS ${work}/installed_study/case_08.csv OR NOT EXISTS ${work}/installed_study/index.html
   OR NOT EXISTS ${work}/installed_study/report/plotly-cartesian.min.js)
  message(FATAL_ERROR "the installed study wrote no case 8 or report into ${work}/installed_study")
endif()
message(STATUS "installed package: `trunkfes study` ran the installed reference study")
