# Layer 'graph': every .cpp in this folder. Dependencies point downward only.
file(GLOB FLOCKBOX_graph_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
flockbox_layer(flockbox_graph SOURCES ${FLOCKBOX_graph_SOURCES} DEPS flockbox_core CGAL::CGAL)
