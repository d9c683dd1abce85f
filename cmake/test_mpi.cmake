cmake_minimum_required(VERSION 3.22)
# The MPI test: `trunkfes select`, `trunkfes study --select` and `trunkfes robustness` on the coarse-grid
# reference study, each run by one process and by `mpirun -np 2` (as root in CI:
# --allow-run-as-root; --oversubscribe for 2 slots on any machine), must write the same bytes,
# file for file.
#   cmake -DTRUNKFES=... -DMPIEXEC=... -DSTUDY=... -DWORK=... -P cmake/test_mpi.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(compare_runs command one two)
  file(GLOB_RECURSE files RELATIVE "${one}" "${one}/*")
  list(LENGTH files n)
  if(n LESS 5)
    message(FATAL_ERROR "${command}: one process wrote only: ${files}")
  endif()
  foreach(f IN LISTS files)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${one}/${f}" "${two}/${f}" RESULT_VARIABLE differ)
    if(NOT differ EQUAL 0)
      message(FATAL_ERROR "${command}: ${f} differs between one process and mpirun -np 2")
    endif()
  endforeach()
  file(GLOB_RECURSE files2 RELATIVE "${two}" "${two}/*")
  if(NOT files STREQUAL files2)
    message(FATAL_ERROR "${command}: the two runs wrote different files: ${files} vs ${files2}")
  endif()
  message(STATUS "${command}: ${n} files identical with 1 process and mpirun -np 2")
endfunction()

foreach(command IN ITEMS select study robustness)
  set(args "${command}" "${STUDY}")
  if(command STREQUAL "study")
    list(APPEND args --select)  # the search too, inside the study's folder
  endif()
  execute_process(COMMAND "${TRUNKFES}" ${args} -o "${WORK}/${command}_one" --threads 2 RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${command}, one process: exit ${rc}\n${out}${err}")
  endif()
  execute_process(COMMAND "${MPIEXEC}" --allow-run-as-root --oversubscribe -np 2 "${TRUNKFES}" ${args} -o "${WORK}/${command}_two"
                          --threads 1 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${command}, mpirun -np 2: exit ${rc}\n${out}${err}")
  endif()
  if(NOT out MATCHES "\\(2 processes\\)")
    message(FATAL_ERROR "${command}: mpirun -np 2 did not run as two processes:\n${out}")
  endif()
  compare_runs("${command}" "${WORK}/${command}_one" "${WORK}/${command}_two")
endforeach()
file(REMOVE_RECURSE "${WORK}")
