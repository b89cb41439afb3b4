# Layer 'render': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_render_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_render SOURCES ${FLOCKBOX_render_SOURCES} DEPS flockbox_core flockbox_io PkgConfig::OSMESA PkgConfig::LIBDEFLATE PNG::PNG Freetype::Freetype)
