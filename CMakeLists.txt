cmake_minimum_required(VERSION 3.25)
# C is enabled because FindHDF5's C component needs a C compiler to probe the library.
project(vibroheap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VIBROHEAP_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
# sqrt and friends inline to one instruction; nothing in vibroheap reads errno after maths.
add_compile_options(-fno-math-errno)
# The DEM's contact loop gains ~20 % from the host's vector instructions (bench/README.md); a
# build meant for other machines sets VIBROHEAP_NATIVE=OFF.
option(VIBROHEAP_NATIVE "Compile for the instruction set of the building machine (-march=native)" ON)
if(VIBROHEAP_NATIVE)
  add_compile_options(-march=native)
  # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics headers when the
  # standard library's string code is vectorised (GCC bug 105593, fixed in 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
# GCC 12 reports -Wrestrict inside std::string concatenation at -O2 (GCC bug 105329): a false
# positive in the standard library, not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(VIBROHEAP_WERROR)
  add_compile_options(-Werror)
endif()
# Plugins record __FILE__ as their source file; print it relative to the checkout.
add_compile_options(-fmacro-prefix-map=${CMAKE_SOURCE_DIR}/=)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres 2.1 REQUIRED)
find_package(toml11 3.7 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Math (distributions of the fit statistics)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)  # terrain grids (docs/terrain.md)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Where `vibroheap plot` finds the one shared plotting script and its interpreter.
set(VIBROHEAP_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with matplotlib and h5py")
set(VIBROHEAP_PLOT_SCRIPT "${CMAKE_SOURCE_DIR}/scripts/plot_figures.py")

# Debian's Ceres is a static library built for generic x86-64: its copies of Eigen's out-of-line
# templates allocate with plain malloc, and the linker may keep them for ours. With the host's
# AVX-512 (-march=native) Eigen would free such blocks with its own 64-byte-aligned allocator
# (AddressSanitizer caught exactly that in the terrain solver's first, incomplete-LU
# preconditioner). Pinning Eigen's allocation alignment to malloc's 16 bytes makes every
# translation unit allocate and free as Ceres's do.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)

# Every library is also linked into the Python extension (python/), a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_subdirectory(framework)
add_subdirectory(contact_laws)
add_subdirectory(transport_laws)
add_subdirectory(fitting)
add_subdirectory(studies)
add_subdirectory(framework/app)
add_subdirectory(python)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
