cmake_minimum_required(VERSION 3.25)
project(camploc VERSION 0.1.0 DESCRIPTION "Camera-only localization daemon for a polar rover"
    LANGUAGES CXX)

option(CAMPLOC_BUILD_TESTS "Build the unit and integration tests" ON)
option(CAMPLOC_BUILD_TOOLS "Build the camploc command-line tools" ON)
option(CAMPLOC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CAMPLOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CAMPLOC_WERROR "Treat compiler warnings as errors" OFF)
option(CAMPLOC_FUZZ "Build the libFuzzer targets (clang, with ASan+UBSan)" OFF)
option(CAMPLOC_WITH_LIBCAMERA "Build the libcamera camera driver when libcamera is found" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CamplocTargets)

# --- dependencies (Debian 12 packages; tools/install-deps.sh installs them) ---
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d videoio
             objdetect)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# Debian installs GeographicLib's CMake support outside CMake's search path;
# its pkg-config file is the dependable way in.
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib>=2.0)
set(CAMPLOC_HAVE_LIBCAMERA OFF)
if(CAMPLOC_WITH_LIBCAMERA)
    pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
    if(LIBCAMERA_FOUND)
        set(CAMPLOC_HAVE_LIBCAMERA ON)
    endif()
endif()

# Debian's yaml-cpp 0.7 exports the plain target name.
if(TARGET yaml-cpp::yaml-cpp)
    set(CAMPLOC_YAML_TARGET yaml-cpp::yaml-cpp)
else()
    set(CAMPLOC_YAML_TARGET yaml-cpp)
endif()

if(CAMPLOC_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    include(GoogleTest)
endif()
if(CAMPLOC_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
endif()

# The fuzz build instruments every camploc library for libFuzzer's coverage
# feedback (the targets themselves link -fsanitize=fuzzer, tests/fuzz.cmake);
# without it libFuzzer sees only the target file's own edges and mutates
# blindly past the parsers it is meant to explore.
if(CAMPLOC_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# --- modules (localize must never link hal or daemon) ---
add_subdirectory(core)
add_subdirectory(localize)
add_subdirectory(hal)
add_subdirectory(daemon)
if(CAMPLOC_BUILD_TOOLS)
    add_subdirectory(tools)
endif()
if(CAMPLOC_BUILD_TESTS)
    add_subdirectory(tests)
endif()

# The module boundaries are checked here, after every module has been
# defined, so they are enforced by the build rather than left to discipline:
# no localize library links hal or daemon, and camplocd (through everything
# it links) links neither the offline mapping nor the evaluation code.
include(CamplocBoundaries)
foreach(_lib IN ITEMS site topological geometric localizer mapping eval)
    camploc_forbid_links(camploc_${_lib} "camploc(::|_)(hal|daemon|can)$"
        "localize libraries are pure computation (docs/architecture.md)")
endforeach()
camploc_forbid_links(camplocd "camploc(::|_)(mapping|eval)$"
    "the daemon runs maps, it does not build or evaluate them (docs/architecture.md)")

# --- installation to FHS paths ---
install(FILES config/camplocd.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/camploc)
install(FILES systemd/camplocd.service DESTINATION lib/systemd/system)
install(FILES systemd/camploc.sysusers DESTINATION lib/sysusers.d RENAME camploc.conf)

message(STATUS "camploc ${PROJECT_VERSION} configuration summary")
message(STATUS "  build type        ${CMAKE_BUILD_TYPE}")
message(STATUS "  tests             ${CAMPLOC_BUILD_TESTS}")
message(STATUS "  tools             ${CAMPLOC_BUILD_TOOLS}")
message(STATUS "  benchmarks        ${CAMPLOC_BUILD_BENCHMARKS}")
message(STATUS "  sanitizers        ${CAMPLOC_SANITIZE} (ASan+UBSan)")
message(STATUS "  fuzz targets      ${CAMPLOC_FUZZ}")
message(STATUS "  warnings as errors ${CAMPLOC_WERROR}")
message(STATUS "  libcamera driver  ${CAMPLOC_HAVE_LIBCAMERA}")
message(STATUS "  OpenCV            ${OpenCV_VERSION}")
message(STATUS "  GeographicLib     ${GEOGRAPHICLIB_VERSION}")

# --- Debian package (cpack -G DEB) ---
include(CamplocPackaging)
