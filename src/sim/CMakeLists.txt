# Layer 'sim': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_sim_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_sim SOURCES ${FLOCKBOX_sim_SOURCES} DEPS flockbox_scenario flockbox_field flockbox_graph flockbox_control flockbox_safety flockbox_world flockbox_io)
