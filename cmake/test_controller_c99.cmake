cmake_minimum_required(VERSION 3.22)
# ctest `controller_c99`: `trunkfes export-controller` writes case 8's table of STUDY; the header
# and the runtime it ships are compiled as firmware would build them (C99, every warning an
# error) with tests/controller/check_table.c, which is run.
#   cmake -DTRUNKFES=<cli> -DCC=<c compiler> -DSTUDY=<toml> -DSOURCE_DIR=<repo> -DWORK=<dir> -P cmake/test_controller_c99.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${TRUNKFES}" export-controller "${STUDY}" --case 8 --no-figures -o "${WORK}/table"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "export-controller failed (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND "${CC}" -std=c99 -Wall -Wextra -Wpedantic -Werror -O2 -I "${WORK}/table"
                        "${SOURCE_DIR}/tests/controller/check_table.c" "${WORK}/table/trunkfes_controller.c" -lm -o "${WORK}/check_table"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the exported header and runtime do not compile as C99 with -Werror (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND "${WORK}/check_table" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_table failed (${rc}):\n${out}${err}")
endif()
