cmake_minimum_required(VERSION 3.25)
project(hoi VERSION 0.1.0 LANGUAGES CXX)

# hoi: retargeting human-object interaction to virtual avatars (Kim et al. 2016) as a product.
# Layers point one way: proto (leaf) <- core <- preprocess, core <- server. See DESIGN.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(HOI_WERROR "Treat warnings as errors" OFF)
option(HOI_SANITIZE_ADDRESS "Build with AddressSanitizer and UBSan" OFF)
option(HOI_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(HOI_BUILD_TESTS "Build the tests" ON)
option(HOI_BUILD_BENCH "Build the benchmarks" ON)

find_program(HOI_CCACHE ccache)
if(HOI_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HOI_CCACHE})
endif()

# Warnings for our own targets only (generated protobuf code gets its own, milder set).
add_library(hoi_warnings INTERFACE)
target_compile_options(hoi_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wimplicit-fallthrough)
if(HOI_WERROR)
  target_compile_options(hoi_warnings INTERFACE -Werror)
endif()

if(HOI_SANITIZE_ADDRESS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HOI_SANITIZE_THREAD)
  # -Wno-tsan: Asio's fenced blocks use atomic_thread_fence, which TSan does not model; GCC
  # warns about each (an error under HOI_WERROR). Asio's own synchronization is mutex-based.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
# liblo (LGPL-2.1+, Debian's liblo-dev): OSC for the daemon's VMC input and output, linked
# dynamically by hoi::server only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)

# TetGen (AGPL-3.0): Debian's libtet1.5-dev. Only hoi::tetgen_mesher (preprocess/) may link it.
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(preprocess)
add_subdirectory(server)
add_subdirectory(clients)

if(HOI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HOI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Licence fence: the daemon and every core library must never link TetGen (AGPL-3.0).
# Checked at generate time over the link closure of each fenced target.
include(cmake/LicenceFence.cmake)
