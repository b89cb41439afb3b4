# Layer 'control': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_control_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/nominal/*.cpp)
flockbox_layer(flockbox_control SOURCES ${FLOCKBOX_control_SOURCES} DEPS flockbox_core)
