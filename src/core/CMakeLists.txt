add_library(flockbox_core INTERFACE)
target_include_directories(flockbox_core INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(flockbox_core INTERFACE Eigen3::Eigen)
