# The Python package as a user installs it, each way into a fresh virtual environment that sees
# Debian's numpy (--system-site-packages), offline:
#   1. `pip install --no-build-isolation --no-index .` from a copy of the source tree (setup.py
#      drives a CMake build of the library and the module alone);
#   2. `cmake --install BUILD --component python --prefix VENV`, this build's module.
# Each environment then imports trunkfes from a folder outside the checkout, checks the version
# against the metadata, the stub beside the package, and solves a posture with the built-in study.
# -DSOURCE_DIR=... -DBUILD_DIR=... -DPYTHON=... -DWORK=...
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(run)
  execute_process(COMMAND ${ARGV} WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# The source tree without its build folders and results (what a user's checkout or tarball holds).
file(GLOB entries RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/*)
foreach(e ${entries})
  if(NOT e MATCHES "^(build.*|results|\\.git|select)$")
    file(COPY ${SOURCE_DIR}/${e} DESTINATION ${WORK}/source)
  endif()
endforeach()

set(check [[
import importlib.metadata, pathlib, sys
import trunkfes
where = pathlib.Path(trunkfes.__file__).resolve()
assert where.is_relative_to(pathlib.Path(sys.prefix).resolve()), f"trunkfes imported from {where}, not {sys.prefix}"
assert (where.parent / "__init__.pyi").is_file() and (where.parent / "py.typed").is_file()
if sys.argv[1] == "pip":
    assert importlib.metadata.version("trunkfes") == trunkfes.__version__
solution = trunkfes.Seated(trunkfes.builtin_study()).solve(8, 20.0, 0.0)
assert solution["feasible"] and solution["max_load"] > 0
print(f"{sys.argv[1]}: trunkfes {trunkfes.__version__} from {where.parent}: case 8 at 20 deg holds {solution['max_load']:.3f} N")
]])
file(WRITE ${WORK}/check.py "${check}")

run(${PYTHON} -m venv --system-site-packages ${WORK}/pip-venv)
run(${WORK}/pip-venv/bin/python -m pip install --no-build-isolation --no-index --disable-pip-version-check ${WORK}/source)
run(${WORK}/pip-venv/bin/python ${WORK}/check.py pip)
message(STATUS "${run_output}")

run(${PYTHON} -m venv --system-site-packages ${WORK}/cmake-venv)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --component python --prefix ${WORK}/cmake-venv)
run(${WORK}/cmake-venv/bin/python ${WORK}/check.py cmake)
message(STATUS "${run_output}")
file(REMOVE_RECURSE ${WORK})
