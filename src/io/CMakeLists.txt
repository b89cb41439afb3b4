# Layer 'io': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_io_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_io SOURCES ${FLOCKBOX_io_SOURCES} DEPS flockbox_core nlohmann_json::nlohmann_json PkgConfig::HDF5)
