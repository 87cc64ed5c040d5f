cmake_minimum_required(VERSION 3.18)
project(pointjet VERSION 0.1.0 LANGUAGES CXX)

# Release unless the user says otherwise: every number we report is a Release number.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(POINTJET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POINTJET_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(POINTJET_BUILD_TOOLS "Build the pointjet command line" ON)
option(POINTJET_BUILD_PEERS "Build the CGAL/PCL peer comparison when they are found" ON)
option(POINTJET_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(POINTJET_WERROR "Treat compiler warnings in pointjet's own code as errors" OFF)
set(POINTJET_SANITIZE "" CACHE STRING
  "Sanitizers for every target, as -fsanitize takes them: address,undefined or thread")
option(POINTJET_BUILD_PYTHON "Build the Python module (python/; pip install . turns it on)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCL REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)  # render: pictures (libpng-dev)
# nanoflann: the baseline that bench/knn_stages measures pointjet's own KD-tree against.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

include(GNUInstallDirs)
include(cmake/EmbedKernels.cmake)

set(PJ_WARNINGS -Wall -Wextra -Wpedantic -Wno-ignored-attributes)
if(POINTJET_WERROR)
  list(APPEND PJ_WARNINGS -Werror)
endif()
if(POINTJET_SANITIZE)
  # Everything, tests and the CLI included, so that a report names the real frame.
  add_compile_options(-fsanitize=${POINTJET_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${POINTJET_SANITIZE})
endif()

# The library is built from one static component per folder of src/, so that a
# component and its tests build without the others; pointjet::pointjet is all of them.
# Dependencies form a DAG: core <- {reference, opencl, io, eval} <- pipeline, and
# {core, io, eval} <- render.
function(pointjet_component name)
  cmake_parse_arguments(C "" "" "DEPS;EXTRA_SOURCES" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs AND NOT C_EXTRA_SOURCES)
    # A component with no sources yet still links: give it an empty unit.
    set(empty ${CMAKE_CURRENT_BINARY_DIR}/generated/empty_${name}.cpp)
    file(WRITE ${empty} "namespace pointjet { void component_${name}_placeholder() {} }\n")
    set(srcs ${empty})
  endif()
  add_library(pointjet_${name} STATIC ${srcs} ${C_EXTRA_SOURCES})
  add_library(pointjet::${name} ALIAS pointjet_${name})
  target_include_directories(pointjet_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(pointjet_${name} PUBLIC Eigen3::Eigen Threads::Threads ${C_DEPS})
  target_compile_options(pointjet_${name} PRIVATE ${PJ_WARNINGS})
  set_target_properties(pointjet_${name} PROPERTIES EXPORT_NAME ${name})
  set(POINTJET_COMPONENTS ${POINTJET_COMPONENTS} pointjet_${name} PARENT_SCOPE)
endfunction()

pointjet_embed_kernels(POINTJET_KERNEL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/kernels)

pointjet_component(core)
pointjet_component(reference DEPS pointjet_core)
pointjet_component(opencl DEPS pointjet_core OpenCL::OpenCL EXTRA_SOURCES ${POINTJET_KERNEL_SOURCES})
# Where the install writes the compiled programs (tools/CMakeLists.txt) and the library
# looks for them (include/pointjet/kernel_cache.hpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/opencl/program_cache.cpp PROPERTIES
  COMPILE_DEFINITIONS POINTJET_INSTALL_KERNEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/pointjet/kernels")
pointjet_component(io DEPS pointjet_core)
pointjet_component(eval DEPS pointjet_core)
pointjet_component(pipeline DEPS pointjet_core pointjet_reference pointjet_opencl)
pointjet_component(render DEPS pointjet_core pointjet_io pointjet_eval PNG::PNG)

# The one target users link.
add_library(pointjet INTERFACE)
add_library(pointjet::pointjet ALIAS pointjet)
target_link_libraries(pointjet INTERFACE ${POINTJET_COMPONENTS})
set_target_properties(pointjet PROPERTIES EXPORT_NAME pointjet)

if(POINTJET_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(POINTJET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POINTJET_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(POINTJET_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(POINTJET_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Install + find_package(pointjet)
install(TARGETS pointjet ${POINTJET_COMPONENTS} EXPORT pointjetTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/pointjet DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pointjetTargets NAMESPACE pointjet::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pointjet)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/pointjetConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pointjetConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pointjet)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pointjetConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pointjetConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pointjetConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pointjet)
