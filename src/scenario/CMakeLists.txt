# Layer 'scenario': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_scenario_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_scenario SOURCES ${FLOCKBOX_scenario_SOURCES}
  DEPS flockbox_field flockbox_safety flockbox_world flockbox_io nlohmann_json::nlohmann_json CGAL::CGAL PNG::PNG)
