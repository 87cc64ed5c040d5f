# The peer comparison (CGAL, PCL, Open3D): optional. Without CGAL it is skipped with a
# message; PCL MLS rows are added when its libraries are found, Open3D rows when the
# Python that runs open3d_peers.py imports open3d (checked at run time). Install them
# with scripts/install-peers.sh.
find_package(CGAL QUIET)
if(NOT CGAL_FOUND)
  message(STATUS "bench/peers: CGAL not found: the peer comparison is skipped (scripts/install-peers.sh)")
  return()
endif()
find_package(TBB QUIET)
include(CGAL_TBB_support OPTIONAL)
include(CGAL_Eigen3_support OPTIONAL)
if(NOT TARGET CGAL::Eigen3_support)
  message(STATUS "bench/peers: CGAL found without Eigen support: the peer comparison is skipped")
  return()
endif()

add_executable(peers peers.cpp cgal_peers.cpp pcl_peers.cpp open3d_peers.cpp)
target_link_libraries(peers PRIVATE pointjet CGAL::CGAL CGAL::Eigen3_support)
if(TARGET CGAL::TBB_support)
  target_link_libraries(peers PRIVATE CGAL::TBB_support)
else()
  message(STATUS "bench/peers: TBB not found: CGAL runs sequentially")
endif()
target_compile_definitions(peers PRIVATE PJ_SHARED_DATA_DIR="${PJ_SHARED_DATA}"
                                         PJ_OPEN3D_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/open3d_peers.py")
target_include_directories(peers PRIVATE ${PROJECT_SOURCE_DIR}/src)
# CGAL's headers are not clean under -Wpedantic; our own files are, so warnings stay on
# for them only.
set_source_files_properties(peers.cpp open3d_peers.cpp PROPERTIES COMPILE_OPTIONS "${PJ_WARNINGS}")

# pointjet against CGAL in one process, with the ratios of the speed aim (docs/benchmarks.md).
add_executable(bench_vs_cgal bench_vs_cgal.cpp)
target_link_libraries(bench_vs_cgal PRIVATE pointjet CGAL::CGAL CGAL::Eigen3_support)
if(TARGET CGAL::TBB_support)
  target_link_libraries(bench_vs_cgal PRIVATE CGAL::TBB_support)
endif()
target_include_directories(bench_vs_cgal PRIVATE ${PROJECT_SOURCE_DIR}/src)

# PCL: its PCLConfig.cmake fails on Debian 12 (VTK wants MPI::MPI_C), so link the few
# libraries MovingLeastSquares needs by hand.
find_path(PJ_PCL_INCLUDE_DIR pcl/surface/mls.h PATH_SUFFIXES pcl-1.13 pcl-1.14 pcl-1.12)
find_library(PJ_PCL_COMMON pcl_common)
find_library(PJ_PCL_SEARCH pcl_search)
find_library(PJ_PCL_KDTREE pcl_kdtree)
find_library(PJ_PCL_SURFACE pcl_surface)
find_library(PJ_LZ4 lz4)
find_package(OpenMP QUIET)
if(PJ_PCL_INCLUDE_DIR AND PJ_PCL_COMMON AND PJ_PCL_SEARCH AND PJ_PCL_KDTREE AND PJ_PCL_SURFACE
   AND PJ_LZ4 AND OpenMP_CXX_FOUND)
  message(STATUS "bench/peers: PCL found (${PJ_PCL_INCLUDE_DIR}): MLS rows enabled")
  target_compile_definitions(peers PRIVATE PJ_HAVE_PCL)
  target_include_directories(peers SYSTEM PRIVATE ${PJ_PCL_INCLUDE_DIR})
  target_link_libraries(peers PRIVATE ${PJ_PCL_SURFACE} ${PJ_PCL_SEARCH} ${PJ_PCL_KDTREE} ${PJ_PCL_COMMON}
                        ${PJ_LZ4} OpenMP::OpenMP_CXX)
else()
  message(STATUS "bench/peers: PCL not found: MLS rows skipped")
endif()
