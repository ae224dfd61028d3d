cmake_minimum_required(VERSION 3.18)
project(fatigue_dhm_step_core LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# The algorithms come from the pin wheel's libpinocchio_default (its explicit template
# instantiations, PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): this module compiles none of them,
# which keeps the build short and runs the wheel's own optimised code. The Model and Data
# this module makes must then have the wheel's layout: the same Pinocchio headers, Eigen 3.4,
# the x86-64 baseline (no -march=native, which would change Eigen's alignment) and the
# libstdc++ C++11 ABI. test/test_compiled_physics.py checks the result against the python path.

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import cmeel; print(cmeel.__path__[0] + '.prefix')"
                OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT EXISTS "${CMEEL_PREFIX}")
  # cmeel < 0.50 has no __path__ ending: the prefix sits beside it in site-packages
  execute_process(COMMAND "${Python_EXECUTABLE}" -c
                  "import sysconfig, os; print(os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix'))"
                  OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
list(PREPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
message(STATUS "cmeel prefix (pin, Eigen, Boost): ${CMEEL_PREFIX}")

# Pinocchio's own CMake config asks for the build-time packages of the wheel (urdfdom headers,
# coal, OpenMP) that a runtime install lacks; the headers and libpinocchio_default need only
# Eigen and Boost, so the target is made here with the compile definitions of
# pinocchio::pinocchio_headers and pinocchio::pinocchio_default.
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(Boost REQUIRED COMPONENTS serialization CONFIG)
find_path(PINOCCHIO_INCLUDE_DIR pinocchio/config.hpp PATHS "${CMEEL_PREFIX}/include" NO_DEFAULT_PATH REQUIRED)
find_library(PINOCCHIO_DEFAULT_LIBRARY pinocchio_default PATHS "${CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
add_library(pinocchio_wheel INTERFACE)
target_include_directories(pinocchio_wheel INTERFACE "${PINOCCHIO_INCLUDE_DIR}")
target_compile_definitions(pinocchio_wheel INTERFACE BOOST_MPL_LIMIT_LIST_SIZE=30
  BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12
  PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
target_link_libraries(pinocchio_wheel INTERFACE "${PINOCCHIO_DEFAULT_LIBRARY}" Eigen3::Eigen Boost::boost
  Boost::serialization)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)

# DAQP 0.11.0, the C sources of the daqp wheel's source distribution (MIT, third_party/daqp/LICENSE),
# with the wheel's own compile flags: the contact problems are solved by the same code.
file(GLOB DAQP_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/third_party/daqp/src/*.c")
add_library(daqp_static STATIC ${DAQP_SOURCES})
target_include_directories(daqp_static PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/third_party/daqp/include")
target_compile_options(daqp_static PRIVATE -O3 -fassociative-math -fno-signed-zeros -fno-trapping-math)
set_target_properties(daqp_static PROPERTIES POSITION_INDEPENDENT_CODE ON)

# NOMINSIZE: nanobind compiles a module with -Os by default, which leaves Eigen's small
# expressions un-inlined (the step ran 3x slower).
nanobind_add_module(fatigue_dhm_step_core NB_STATIC NOMINSIZE src/step_core.cpp src/model_io.cpp)
target_link_libraries(fatigue_dhm_step_core PRIVATE pinocchio_wheel daqp_static)
# the module lies in site-packages beside cmeel.prefix: find libpinocchio and Boost there
set_target_properties(fatigue_dhm_step_core PROPERTIES INSTALL_RPATH "$ORIGIN/cmeel.prefix/lib;${CMEEL_PREFIX}/lib"
                      BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS fatigue_dhm_step_core LIBRARY DESTINATION .)
