# Programs in bench/: bench_<name>.cpp are Google Benchmark programs; others (sweeps) plain.
find_package(benchmark REQUIRED)
# Every bench/*.cpp is one program (Google Benchmark programs are named bench_*).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
get_filename_component(PJ_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
foreach(f ${bench_srcs})
  get_filename_component(stem ${f} NAME_WE)
  add_executable(${stem} ${f})
  target_link_libraries(${stem} PRIVATE pointjet benchmark::benchmark)
  target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/src ${NANOFLANN_INCLUDE_DIR})
  target_compile_definitions(${stem} PRIVATE PJ_SHARED_DATA_DIR="${PJ_SHARED_DATA}")
  target_compile_options(${stem} PRIVATE ${PJ_WARNINGS})
endforeach()
# The CGAL / PCL peer comparison, built only when they are found.
if(POINTJET_BUILD_PEERS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/peers/CMakeLists.txt)
  add_subdirectory(peers)
  add_subdirectory(outliers)
endif()
