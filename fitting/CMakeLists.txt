# Ceres appears only in this folder (a translation unit including it takes ~20 s to compile here).
file(GLOB fitting_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibroheap_fitting ${fitting_sources})
target_link_libraries(vibroheap_fitting PUBLIC vibroheap_framework PRIVATE vibroheap_transport_laws vibroheap_excitations Ceres::ceres)
