# The framework: registry, parameters, study files, HDF5 I/O, progress, the study runner.
add_custom_target(vibroheap_git_sha
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/git_sha.cpp
          -P ${CMAKE_SOURCE_DIR}/cmake/git_sha.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_sha.cpp
  COMMENT "Stamping git SHA")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/version.cpp.in
  "namespace vibroheap { extern const char* const kVersion = \"@PROJECT_VERSION@\"; }\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(vibroheap_framework
  src/core/cpu.cpp
  src/core/error.cpp
  src/core/geometry.cpp
  src/core/parameters.cpp
  src/core/progress.cpp
  src/core/registry.cpp
  src/core/units.cpp
  src/config/study_file.cpp
  src/io/frame_store.cpp
  src/io/output_file.cpp
  src/io/paths.cpp
  src/analysis/data_table.cpp
  src/analysis/depth_profiles.cpp
  src/analysis/profile_analysis.cpp
  src/analysis/profile_sequence.cpp
  src/continuum/random_walk.cpp
  src/continuum/setup.cpp
  src/continuum/solver.cpp
  src/continuum/steady_profile.cpp
  src/dem/checkpoint.cpp
  src/dem/contact_list.cpp
  src/dem/heap.cpp
  src/dem/grains.cpp
  src/dem/lammps.cpp
  src/dem/lammps_dump.cpp
  src/dem/measurement.cpp
  src/dem/dem_run.cpp
  src/dem/simulation.cpp
  src/dem/thread_team.cpp
  src/dem/xdmf.cpp
  src/ensemble/results.cpp
  src/ensemble/runner.cpp
  src/ensemble/sweep.cpp
  src/fitting/fit_result.cpp
  src/study/export_csv.cpp
  src/study/figure.cpp
  src/study/run.cpp
  src/study/shear_band.cpp
  src/terrain/netcdf.cpp
  src/terrain/raster.cpp
  src/terrain/solver.cpp
  src/terrain/xdmf.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/git_sha.cpp)
add_dependencies(vibroheap_framework vibroheap_git_sha)
target_include_directories(vibroheap_framework PUBLIC include)
target_compile_definitions(vibroheap_framework PRIVATE
  VIBROHEAP_PYTHON="${VIBROHEAP_PYTHON}" VIBROHEAP_PLOT_SCRIPT="${VIBROHEAP_PLOT_SCRIPT}"
  VIBROHEAP_TOML11_VERSION="${toml11_VERSION}" VIBROHEAP_CERES_VERSION="${Ceres_VERSION}")
# HDF5 and toml11 stay private: only src/io and src/config include them.
target_include_directories(vibroheap_framework PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(vibroheap_framework PRIVATE ${HDF5_C_LIBRARIES} toml11::toml11 ZLIB::ZLIB Boost::headers)
# Public: transport_law.hpp differentiates the laws by their parameters with Ceres's header-only Jets (on Eigen).
target_link_libraries(vibroheap_framework PUBLIC Eigen3::Eigen)
# netCDF grids (terrain/raster.hpp), Debian's libnetcdf-dev through pkg-config.
target_link_libraries(vibroheap_framework PRIVATE PkgConfig::NETCDF)
target_link_libraries(vibroheap_framework PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
# The DEM's kicks and drift are loops over each thread's range of grains that the compiler
# vectorises, with a scalar remainder; where it fuses a multiply and an add differs between the
# two, so a grain's bits would depend on where its thread's range ends, and the borders follow
# the threads' measured speed (1 ulp in v once a trial rebuild schedule moved a border onto such a
# grain, DemDeterminism.OneTwoAndThreeThreadsAreBitwiseEqual). No contraction there.
set_source_files_properties(src/dem/simulation.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The same holds for the contact loop (contact_loop.hpp), whose pair forces are computed in vector
# lanes a block of pairs at a time, with a remainder whose size follows the thread ranges: no
# contraction wherever it is compiled (the law plugins, the tests that build kernels).
add_library(vibroheap_contact_loop INTERFACE)
target_compile_options(vibroheap_contact_loop INTERFACE -ffp-contract=off)

# Plugin folders: every .cpp is compiled, so a new plugin is its file plus one line in register.cpp.
file(GLOB excitation_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/excitations/*.cpp)
add_library(vibroheap_excitations ${excitation_sources})
target_include_directories(vibroheap_excitations PUBLIC excitations)
target_link_libraries(vibroheap_excitations PUBLIC vibroheap_framework)

file(GLOB initial_profile_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/initial_profiles/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/initial_terrains/*.cpp)  # the terrain solver's shapes live beside the profiles'
add_library(vibroheap_initial_profiles ${initial_profile_sources})
target_link_libraries(vibroheap_initial_profiles PUBLIC vibroheap_framework)

file(GLOB measurement_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/measurements/*.cpp)
add_library(vibroheap_measurements ${measurement_sources})
target_link_libraries(vibroheap_measurements PUBLIC vibroheap_framework)
# A measurement's bits must not depend on where the compiler fuses a multiply and an add (W'_vib's
# running sum was rounded differently once it moved into its own file): no contraction here. The
# measurements are not the hot loop.
target_compile_options(vibroheap_measurements PRIVATE -ffp-contract=off)

file(GLOB analysis_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analyses/*.cpp)
add_library(vibroheap_analyses ${analysis_sources})
target_link_libraries(vibroheap_analyses PUBLIC vibroheap_framework)
