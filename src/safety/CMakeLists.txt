# Layer 'safety': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_safety_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_safety SOURCES ${FLOCKBOX_safety_SOURCES} DEPS flockbox_control flockbox_core CGAL::CGAL gmp)
# Per-agent filters on threads (core/parallel_for.hpp); without OpenMP the stage runs sequentially.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(flockbox_safety PRIVATE OpenMP::OpenMP_CXX)
endif()
