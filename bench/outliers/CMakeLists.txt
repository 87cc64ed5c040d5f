# Outlier detection and normal orientation against CGAL (remove_outliers,
# mst_orient_normals) and PCL (StatisticalOutlierRemoval): docs/outliers.md. Built only
# when both are found (scripts/install-peers.sh).
find_package(CGAL QUIET)
find_path(PJ_PCL_FILTERS_INCLUDE_DIR pcl/filters/statistical_outlier_removal.h
          PATH_SUFFIXES pcl-1.13 pcl-1.14 pcl-1.12)
find_library(PJ_PCL_FILTERS pcl_filters)
find_library(PJ_PCL_COMMON_LIB pcl_common)
find_library(PJ_PCL_SEARCH_LIB pcl_search)
find_library(PJ_PCL_KDTREE_LIB pcl_kdtree)
find_library(PJ_LZ4_LIB lz4)
if(NOT CGAL_FOUND OR NOT PJ_PCL_FILTERS_INCLUDE_DIR OR NOT PJ_PCL_FILTERS)
  message(STATUS "bench/outliers: CGAL or PCL filters not found: skipped")
  return()
endif()
find_package(TBB QUIET)
include(CGAL_TBB_support OPTIONAL)
include(CGAL_Eigen3_support OPTIONAL)
add_executable(outliers_bench outliers_bench.cpp peers_cleanup.cpp)
target_link_libraries(outliers_bench PRIVATE pointjet CGAL::CGAL)
if(TARGET CGAL::Eigen3_support)
  target_link_libraries(outliers_bench PRIVATE CGAL::Eigen3_support)
endif()
if(TARGET CGAL::TBB_support)
  target_link_libraries(outliers_bench PRIVATE CGAL::TBB_support)
endif()
target_include_directories(outliers_bench SYSTEM PRIVATE ${PJ_PCL_FILTERS_INCLUDE_DIR})
target_link_libraries(outliers_bench PRIVATE ${PJ_PCL_FILTERS} ${PJ_PCL_SEARCH_LIB}
                      ${PJ_PCL_KDTREE_LIB} ${PJ_PCL_COMMON_LIB} ${PJ_LZ4_LIB})
target_compile_definitions(outliers_bench PRIVATE PJ_SHARED_DATA_DIR="${PJ_SHARED_DATA}")
# CGAL's and PCL's headers are not clean under -Wpedantic; our own file is.
set_source_files_properties(outliers_bench.cpp PROPERTIES COMPILE_OPTIONS "${PJ_WARNINGS}")
