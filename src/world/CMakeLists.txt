# Layer 'world': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_world_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_world SOURCES ${FLOCKBOX_world_SOURCES} DEPS flockbox_core box2d::box2d)
