add_library(vibroheap_transport_laws
  linear_diffusion.cpp ndt.cpp ndt_shear_band.cpp ndt_surface.cpp roering1999.cpp sanchez2007.cpp
  register.cpp)
target_include_directories(vibroheap_transport_laws PUBLIC .)
target_link_libraries(vibroheap_transport_laws PUBLIC vibroheap_framework)
