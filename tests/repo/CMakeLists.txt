# Checks on the repository itself (no flockbox library): nothing points outside the checkout, and
# every source has its mirror test or a documented reason (docs/ARCHITECTURE.md).
file(GLOB FLOCKBOX_repo_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FLOCKBOX_repo_TESTS})
  get_filename_component(tname ${src} NAME_WE)
  flockbox_test(${tname} SOURCES ${src} LABELS repo)
endforeach()
