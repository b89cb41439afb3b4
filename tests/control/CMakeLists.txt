# One gtest executable per test_<source>.cpp, mirroring src/control/<source>.cpp (and nominal/<source>.cpp).
file(GLOB FLOCKBOX_control_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/nominal/test_*.cpp)
foreach(src ${FLOCKBOX_control_TESTS})
  get_filename_component(tname ${src} NAME_WE)
  flockbox_test(${tname} SOURCES ${src} DEPS flockbox_control LABELS control)
endforeach()
