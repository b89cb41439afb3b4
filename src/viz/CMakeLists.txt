# Layer 'viz': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_viz_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_viz SOURCES ${FLOCKBOX_viz_SOURCES} DEPS flockbox_render flockbox_sim)
