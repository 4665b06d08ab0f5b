cmake_minimum_required(VERSION 3.18)
# The version is written once, in pyproject.toml: scikit-build-core passes it as
# SKBUILD_PROJECT_VERSION; a plain CMake build reads the same line.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(TYREFRIC_VERSION ${SKBUILD_PROJECT_VERSION})
else()
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml TYREFRIC_VERSION_LINE REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
  string(REGEX REPLACE "^version = \"([0-9.]+)\".*" "\\1" TYREFRIC_VERSION "${TYREFRIC_VERSION_LINE}")
endif()
project(tyrefric VERSION ${TYREFRIC_VERSION} LANGUAGES CXX)

# Options (all prefixed TYREFRIC_).
option(TYREFRIC_BUILD_PYTHON "Build the pybind11 extension tyrefric._core" OFF)
option(TYREFRIC_WERROR "Treat warnings as errors on tyrefric's own targets" OFF)
option(TYREFRIC_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TYREFRIC_FUZZ "Build the libFuzzer targets in tests/cpp/fuzz (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The core is linked into the Python extension (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_package(tomlplusplus 3 REQUIRED)
endif()
find_package(ZLIB REQUIRED)  # gzip-compressed candump logs

# Warnings for our own targets only, never via global CMAKE_CXX_FLAGS.
add_library(tyrefric_warnings INTERFACE)
target_compile_options(tyrefric_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${TYREFRIC_WERROR}>:-Werror>)
if(TYREFRIC_SANITIZE)
  # halt_on_error semantics: UBSan findings abort instead of only printing.
  target_compile_options(tyrefric_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(tyrefric_warnings INTERFACE -fsanitize=address,undefined)
endif()

# One library target; each area's sources live in cpp/src/<area>/.
file(GLOB_RECURSE TYREFRIC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(tyrefric_core ${TYREFRIC_CORE_SOURCES})
add_library(tyrefric::core ALIAS tyrefric_core)
set_target_properties(tyrefric_core PROPERTIES EXPORT_NAME core OUTPUT_NAME tyrefric)
# tyrefric/version.hpp is generated (from the project version) next to the other headers.
configure_file(cpp/include/tyrefric/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/tyrefric/version.hpp @ONLY)
target_include_directories(tyrefric_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers shared between areas (e.g. config/table_reader.hpp), not installed.
target_include_directories(tyrefric_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(tyrefric_core PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:tyrefric_warnings> tomlplusplus::tomlplusplus ZLIB::ZLIB)
target_compile_features(tyrefric_core PUBLIC cxx_std_17)
# The library never reads errno after a math call: without it sqrt and friends inline to one
# instruction instead of a call on the error path (results are the same; no fast-math).
target_compile_options(tyrefric_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-fno-math-errno>)
# Where the installed default data (config, DBCs) lives, for programs that want the bundled car.
target_compile_definitions(tyrefric_core PRIVATE
  TYREFRIC_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/tyrefric")

# Executables (tyrefric-ecu and friends) live in cpp/apps/<name>.cpp.
file(GLOB TYREFRIC_APPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/*.cpp)
set(TYREFRIC_APP_TARGETS)
foreach(app_src ${TYREFRIC_APPS})
  get_filename_component(app_name ${app_src} NAME_WE)
  add_executable(${app_name} ${app_src})
  target_link_libraries(${app_name} PRIVATE tyrefric::core tyrefric_warnings)
  list(APPEND TYREFRIC_APP_TARGETS ${app_name})
endforeach()

if(TYREFRIC_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB TYREFRIC_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${TYREFRIC_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE tyrefric::core tyrefric_warnings)
  install(TARGETS _core LIBRARY DESTINATION tyrefric)
  if(TYREFRIC_APP_TARGETS)
    # Console programs go into the wheel's scripts directory (on PATH after pip install).
    install(TARGETS ${TYREFRIC_APP_TARGETS} RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
  endif()
else()
  include(CTest)
  if(BUILD_TESTING)
    add_subdirectory(tests/cpp)
  endif()
  if(TYREFRIC_FUZZ)
    enable_testing()  # also with BUILD_TESTING=OFF (scripts/fuzz.sh builds only the fuzzers)
    add_subdirectory(tests/cpp/fuzz)
  endif()
  option(TYREFRIC_BUILD_BENCHMARKS "Build the C++ benchmark programs in benchmarks/" ON)
  if(TYREFRIC_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()

  install(TARGETS tyrefric_core ${TYREFRIC_APP_TARGETS} EXPORT tyrefricTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY cpp/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/tyrefric/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tyrefric)
  # The bundled reference-car data, shared with the Python package.
  install(DIRECTORY python/tyrefric/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tyrefric)
  install(EXPORT tyrefricTargets NAMESPACE tyrefric:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tyrefric)
  configure_package_config_file(cmake/tyrefricConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/tyrefricConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tyrefric)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tyrefricConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tyrefricConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/tyrefricConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tyrefric)
endif()
