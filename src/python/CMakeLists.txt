# The Python module: build/python/flockbox/ (the compiled _flockbox plus the package files), importable
# with PYTHONPATH=build/python (docs/python.md). It links the same layer libraries as the CLI.
file(GLOB FLOCKBOX_python_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_flockbox MODULE NO_EXTRAS ${FLOCKBOX_python_SOURCES})
target_link_libraries(_flockbox PRIVATE flockbox_app flockbox_warnings)
set(FLOCKBOX_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/flockbox)
set_target_properties(_flockbox PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FLOCKBOX_PYTHON_PACKAGE_DIR})

# The pure-Python part of the package (subpackages such as flockbox/envs included) and its type stubs,
# copied next to the extension.
file(GLOB_RECURSE FLOCKBOX_python_PACKAGE_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/flockbox
     ${CMAKE_CURRENT_SOURCE_DIR}/flockbox/*)
list(FILTER FLOCKBOX_python_PACKAGE_FILES EXCLUDE REGEX "__pycache__")
set(FLOCKBOX_python_PACKAGE_OUTPUTS)
foreach(rel ${FLOCKBOX_python_PACKAGE_FILES})
  set(out ${FLOCKBOX_PYTHON_PACKAGE_DIR}/${rel})
  add_custom_command(OUTPUT ${out}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/flockbox/${rel} ${out}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flockbox/${rel})
  list(APPEND FLOCKBOX_python_PACKAGE_OUTPUTS ${out})
endforeach()
# Package data: the named scenarios (load_scenario("default")), so that an installed package has them.
file(GLOB_RECURSE FLOCKBOX_python_SCENARIOS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/assets/scenarios
     ${PROJECT_SOURCE_DIR}/assets/scenarios/*.json)
foreach(rel ${FLOCKBOX_python_SCENARIOS})
  set(out ${FLOCKBOX_PYTHON_PACKAGE_DIR}/scenarios/${rel})
  add_custom_command(OUTPUT ${out}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/assets/scenarios/${rel} ${out}
                     DEPENDS ${PROJECT_SOURCE_DIR}/assets/scenarios/${rel})
  list(APPEND FLOCKBOX_python_PACKAGE_OUTPUTS ${out})
endforeach()
add_custom_target(flockbox_python_package ALL DEPENDS ${FLOCKBOX_python_PACKAGE_OUTPUTS})
add_dependencies(_flockbox flockbox_python_package)
