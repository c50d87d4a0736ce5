# SPDX-License-Identifier: BSD-3-Clause
# The Python package lrpnoise (docs/python.md): the compiled module lrpnoise._lrpnoise (pybind11)
# and the pure-Python files beside it. The build tree holds a package that imports as it is
# (<build>/python/lrpnoise/, the tests put <build>/python on PYTHONPATH); `pip install .`
# (pyproject.toml, setup.py) builds the target lrpnoise_python and packs the same files.
pybind11_add_module(lrpnoise_python MODULE NO_EXTRAS lrpnoise_module.cpp)
set(lrp_python_package ${CMAKE_CURRENT_BINARY_DIR}/lrpnoise)
set_target_properties(lrpnoise_python PROPERTIES OUTPUT_NAME _lrpnoise LIBRARY_OUTPUT_DIRECTORY ${lrp_python_package}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(lrpnoise_python PRIVATE lrp::lrp lrp_io TBB::tbb)
# The static libraries' symbols stay inside the module: nothing of lrp:: is exported to other
# extensions in the same Python.
target_link_options(lrpnoise_python PRIVATE -Wl,--exclude-libs,ALL)
# Model.trace() where the build has the Embree renderer (LRP_BUILD_TRACE); else it raises.
if(TARGET lrp_trace)
  target_link_libraries(lrpnoise_python PRIVATE lrp_trace)
  target_compile_definitions(lrpnoise_python PRIVATE LRP_HAVE_TRACE)
endif()

# The pure-Python files, copied at build time so that an edit reaches the build tree's package.
set(lrp_python_files __init__.py __init__.pyi py.typed farm.py)
set(lrp_python_copies)
foreach(f ${lrp_python_files})
  add_custom_command(OUTPUT ${lrp_python_package}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/lrpnoise/${f} ${lrp_python_package}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lrpnoise/${f})
  list(APPEND lrp_python_copies ${lrp_python_package}/${f})
endforeach()
add_custom_target(lrpnoise_python_files ALL DEPENDS ${lrp_python_copies})
add_dependencies(lrpnoise_python lrpnoise_python_files)

if(LRP_BUILD_TESTS)
  # One ctest test per file, run by Debian's python3 (Python3_EXECUTABLE: numpy and OIIO's
  # bindings, which read the command's EXRs). -P keeps python/ off sys.path: its lrpnoise/ is the
  # sources, without the compiled module; the build tree's package comes from PYTHONPATH.
  set(lrp_python_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "LRPNOISE=$<TARGET_FILE:lrpnoise>"
                     "LRP_DATA=${PROJECT_SOURCE_DIR}/data" "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
  set(lrp_python_tests api render threads)
  if(TARGET lrp_trace AND TARGET lrpnoise)
    list(APPEND lrp_python_tests trace)  # Model.trace() against `lrpnoise trace`
  endif()
  foreach(t ${lrp_python_tests})
    add_test(NAME python.${t} COMMAND ${Python3_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.py)
    set_tests_properties(python.${t} PROPERTIES TIMEOUT 300 ENVIRONMENT "${lrp_python_env}")
  endforeach()
  # Whether a second Python thread runs while one renders: nothing else may share the cores meanwhile.
  set_tests_properties(python.threads PROPERTIES RUN_SERIAL ON)
  # lrpnoise.farm against pyoutline (python/farm-requirements.txt, in the venv tools/quickstart.sh
  # makes beside the build tree's package).
  if(EXISTS ${CMAKE_BINARY_DIR}/farm-venv/bin/python)
    add_test(NAME python.farm COMMAND ${CMAKE_BINARY_DIR}/farm-venv/bin/python -P ${CMAKE_CURRENT_SOURCE_DIR}/farm_test.py)
    set_tests_properties(python.farm PROPERTIES TIMEOUT 600
                         ENVIRONMENT "${lrp_python_env};LRP_REF=${PROJECT_SOURCE_DIR}/tests/ref")
  else()
    lrp_note_left_out("the farm test (python.farm): bash tools/quickstart.sh test makes <build>/farm-venv with pyoutline")
  endif()
  # `pip install .` into a venv, offline, reusing this build tree.
  add_test(NAME python.pip_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pip_install_test.sh ${PROJECT_SOURCE_DIR}
                                           ${CMAKE_BINARY_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(python.pip_install PROPERTIES TIMEOUT 600)
endif()
