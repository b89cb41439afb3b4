# pytest files for the Python module (src/python), one ctest entry per file, run by the interpreter
# the module was built for with exactly the documented import path: PYTHONPATH=<build>/python.
file(GLOB FLOCKBOX_python_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(src ${FLOCKBOX_python_TESTS})
  get_filename_component(tname ${src} NAME_WE)
  add_test(NAME python.${tname}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${src}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.${tname} PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;FLOCKBOX_SOURCE_DIR=${PROJECT_SOURCE_DIR};FLOCKBOX_BINARY_DIR=${PROJECT_BINARY_DIR};FLOCKBOX_PYTHON=${Python_EXECUTABLE}")
endforeach()
