# Layer 'field': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_field_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_field SOURCES ${FLOCKBOX_field_SOURCES} DEPS flockbox_core)
