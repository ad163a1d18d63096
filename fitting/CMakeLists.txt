# Ceres appears only in this folder (its headers cost ~20 s per translation unit here).
add_library(vibroheap_fitting register.cpp)
target_link_libraries(vibroheap_fitting PUBLIC vibroheap_framework PRIVATE Ceres::ceres)
