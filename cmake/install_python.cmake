# `cmake --install`: the Python package trunkfes into PREFIX/<site-packages>, run at install time
# (the prefix is known only then: `cmake --install build --prefix P`). The folder is the first of
# the interpreter's own site-packages folders under the prefix (a virtual environment's
# lib/python3.X/site-packages, Debian's /usr/local/lib/python3.X/dist-packages), else its
# posix_prefix folder there, which is then said to need PYTHONPATH.
# Set by the install(CODE) before it: TRUNKFES_PYTHON, TRUNKFES_PYTHON_INSTALL_DIR, TRUNKFES_PYTHON_FILES.
set(prefix "${CMAKE_INSTALL_PREFIX}")
if(DEFINED ENV{DESTDIR} AND NOT "$ENV{DESTDIR}" STREQUAL "")
  message(FATAL_ERROR "the Python package does not support DESTDIR installs: give --prefix instead")
endif()
if(NOT TRUNKFES_PYTHON_INSTALL_DIR STREQUAL "")
  set(site "${prefix}/${TRUNKFES_PYTHON_INSTALL_DIR}")
  set(searched TRUE)
else()
  execute_process(
    COMMAND "${TRUNKFES_PYTHON}" -c [[
import os, site, sys, sysconfig
prefix = os.path.realpath(sys.argv[1])
for d in site.getsitepackages():
    if os.path.realpath(d).startswith(prefix + os.sep):
        print("searched;" + d)
        break
else:
    v = {"base": sys.argv[1], "platbase": sys.argv[1]}
    print("not-searched;" + sysconfig.get_path("platlib", "posix_prefix", vars=v))
]] "${prefix}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE answer ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${TRUNKFES_PYTHON} could not say where its packages go under ${prefix}: ${err}")
  endif()
  list(GET answer 0 where)
  list(GET answer 1 site)
  if(where STREQUAL "searched")
    set(searched TRUE)
  else()
    set(searched FALSE)
  endif()
endif()
file(INSTALL ${TRUNKFES_PYTHON_FILES} DESTINATION "${site}/trunkfes")
if(NOT searched)
  message(STATUS "Python package trunkfes installed in ${site}: ${TRUNKFES_PYTHON} does not search it; "
                 "add it to PYTHONPATH")
endif()
