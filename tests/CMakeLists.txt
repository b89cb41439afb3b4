include(GoogleTest)
foreach(layer core io field graph control safety world render scenario sim viz app python repo)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

# The ASan + UBSan build of this suite and the fuzzers, as tests of the main build (cmake/sanitizers.cmake).
flockbox_sanitizer_tests()
