add_library(vibroheap_studies
  continuum_relaxation/continuum_relaxation.cpp
  dem_heap/dem_heap.cpp
  random_walk/random_walk.cpp
  roering_vs_ndt/roering_vs_ndt.cpp
  synthetic_profiler/synthetic_profiler.cpp
  excitation_trace/excitation_trace.cpp
  fit_lab_data/fit_lab_data.cpp
  itokawa_crater/itokawa_crater.cpp
  register.cpp)
target_link_libraries(vibroheap_studies PUBLIC vibroheap_framework vibroheap_transport_laws vibroheap_excitations vibroheap_initial_profiles vibroheap_contact_laws)
