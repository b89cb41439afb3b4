# Layer 'sim': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_sim_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_sim SOURCES ${FLOCKBOX_sim_SOURCES} DEPS flockbox_scenario flockbox_field flockbox_graph flockbox_control flockbox_safety flockbox_world flockbox_io)
# Per-agent stages on threads (core/parallel_for.hpp); without OpenMP they run sequentially.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(flockbox_sim PRIVATE OpenMP::OpenMP_CXX)
endif()
