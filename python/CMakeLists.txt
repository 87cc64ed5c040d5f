# The Python module pointjet._pointjet (nanobind). pip install . builds it through
# scikit-build-core (pyproject.toml), which builds only this target and installs only the
# `python` component into the wheel; a plain CMake build turns it on with
# -DPOINTJET_BUILD_PYTHON=ON (nanobind then comes from `python -m nanobind --cmake_dir`).
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
if(NOT nanobind_ROOT AND NOT nanobind_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_pointjet NB_STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bindings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/params.cpp)
target_include_directories(_pointjet PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Only what the module calls: the pipeline (with both backends) and the file formats.
target_link_libraries(_pointjet PRIVATE pointjet_pipeline pointjet_io)
target_compile_options(_pointjet PRIVATE ${PJ_WARNINGS})

install(TARGETS _pointjet LIBRARY DESTINATION pointjet COMPONENT python)

# ctest -L python: the wheel's own test (scripts/test-python.sh builds the wheel in a fresh
# virtual environment and runs pytest against the installed package, with this CLI).
if(POINTJET_BUILD_TESTS AND NOT SKBUILD AND TARGET pointjet_cli)
  add_test(NAME python_package COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-python.sh)
  set_tests_properties(python_package PROPERTIES LABELS python TIMEOUT 1800
    ENVIRONMENT "POINTJET_CLI=$<TARGET_FILE:pointjet_cli>")
endif()
