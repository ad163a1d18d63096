# Ceres appears only in this folder (a translation unit including it takes ~20 s to compile here).
add_library(vibroheap_fitting
  aggregate.cpp exponential_profile.cpp least_squares.cpp linear.cpp saturating_exponential.cpp ndt_steady_flow.cpp random_walk.cpp relaxation_sequence.cpp ndt.cpp ndt_shear_band.cpp ndt_surface.cpp
  roering1999.cpp shear_band_ratio.cpp register.cpp)
target_link_libraries(vibroheap_fitting PUBLIC vibroheap_framework PRIVATE vibroheap_transport_laws vibroheap_excitations Ceres::ceres)
