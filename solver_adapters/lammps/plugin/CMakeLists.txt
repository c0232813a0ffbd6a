# PipeBench SPH plugin for the LAMMPS PyPI wheel. Configure with
#   -DLAMMPS_WHEEL_DIR=<site-packages>/lammps -DMPI_HOME=<venv>
# (solver_adapters/lammps/plugin.py does this).
cmake_minimum_required(VERSION 3.16)
project(pipebench_sph LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The wheel's LAMMPS_Targets.cmake derives its install prefix three directories above itself,
# which inside the wheel lands on site-packages instead of site-packages/lammps. Present the
# wheel under a prefix with the layout that file expects, made of links to the wheel's files.
set(LAMMPS_WHEEL_DIR "" CACHE PATH "the installed lammps Python package (site-packages/lammps)")
if(NOT EXISTS "${LAMMPS_WHEEL_DIR}/cmake/LAMMPS/LAMMPSConfig.cmake")
  message(FATAL_ERROR "LAMMPS_WHEEL_DIR='${LAMMPS_WHEEL_DIR}' holds no cmake/LAMMPS/LAMMPSConfig.cmake")
endif()
set(_prefix "${CMAKE_BINARY_DIR}/wheel-prefix")
file(MAKE_DIRECTORY "${_prefix}/lib/cmake")
foreach(_item lmp phana liblammps.so.0 include)
  file(CREATE_LINK "${LAMMPS_WHEEL_DIR}/${_item}" "${_prefix}/${_item}" SYMBOLIC)
endforeach()
file(CREATE_LINK "${LAMMPS_WHEEL_DIR}/cmake/LAMMPS" "${_prefix}/lib/cmake/LAMMPS" SYMBOLIC)
find_package(LAMMPS REQUIRED CONFIG PATHS "${_prefix}/lib/cmake/LAMMPS" NO_DEFAULT_PATH)

add_library(sphwendlandplugin MODULE
  plugin.cpp
  pair_sph_wendland.cpp
  pair_sph_wendland_edac.cpp
  pair_sph_wendland_deltaplus.cpp
  fix_sph_wendland_integrate.cpp
  fix_sph_dem_couple.cpp
  compute_sph_wendland_atom.cpp)
# the wheel installs its headers one level below the exported include directory
target_include_directories(sphwendlandplugin PRIVATE ${LAMMPS_INCLUDE_DIR}/lammps)
target_link_libraries(sphwendlandplugin PRIVATE LAMMPS::lammps)
# sqrt() without the errno branch in the inner loops (nothing here reads errno)
target_compile_options(sphwendlandplugin PRIVATE -Wall -Wextra -fno-math-errno)
# The blocked pair loops vectorise with the host's vector width (AVX2 + FMA on x86-64). No
# vector type crosses the plugin's interface, so the wheel's ABI is kept; the library runs only
# on CPUs like the build host's, so PIPEBENCH_NATIVE=OFF gives the generic x86-64 build.
option(PIPEBENCH_NATIVE "compile for the build host's CPU (-march=native)" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-march=native" PIPEBENCH_HAS_MARCH_NATIVE)
if(PIPEBENCH_NATIVE AND PIPEBENCH_HAS_MARCH_NATIVE)
  target_compile_options(sphwendlandplugin PRIVATE -march=native)
endif()
# OpenMP threads inside a rank (pair_style sph/wendland threads N). Without OpenMP the plugin
# builds serial and refuses threads > 1. The wheel's LAMMPS carries its own libgomp: the plugin
# links that one where it is there, so that one OpenMP runtime serves the process.
option(PIPEBENCH_OPENMP "OpenMP threads in the pair passes" ON)
if(PIPEBENCH_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()
if(PIPEBENCH_OPENMP AND OpenMP_CXX_FOUND)
  file(GLOB _wheel_gomp "${LAMMPS_WHEEL_DIR}/../lammps.libs/libgomp-*.so*")
  if(_wheel_gomp)
    list(GET _wheel_gomp 0 _wheel_gomp)
    separate_arguments(_omp_flags UNIX_COMMAND "${OpenMP_CXX_FLAGS}")
    target_compile_options(sphwendlandplugin PRIVATE ${_omp_flags})
    target_link_libraries(sphwendlandplugin PRIVATE "${_wheel_gomp}")
    message(STATUS "OpenMP: ${OpenMP_CXX_FLAGS}, runtime ${_wheel_gomp}")
  else()
    target_link_libraries(sphwendlandplugin PRIVATE OpenMP::OpenMP_CXX)
    message(STATUS "OpenMP: ${OpenMP_CXX_FLAGS}")
  endif()
else()
  # the serial build ignores the passes' OpenMP pragmas by design
  target_compile_options(sphwendlandplugin PRIVATE -Wno-unknown-pragmas)
  message(STATUS "OpenMP: not used, the plugin runs one thread per rank")
endif()
# LAMMPS autoloads files named *plugin.so from LAMMPS_PLUGIN_PATH
set_target_properties(sphwendlandplugin PROPERTIES PREFIX "" SUFFIX ".so"
  OUTPUT_NAME "sphwendlandplugin")
