# The component framework: libiahrl_graph (container, executor, loader, bringup, ROS 2 graph).
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS Security keystores (src/security.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(zstd REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(lz4 REQUIRED IMPORTED_TARGET liblz4)

# Atomic whole-file writes and CRC-32, DDS-free so the component cores can link it too.
add_library(iahrl_files STATIC src/atomic_file.cpp src/crc32.cpp)
target_include_directories(iahrl_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iahrl_files PRIVATE ZLIB::ZLIB iahrl_warnings)
set_target_properties(iahrl_files PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(iahrl_graph SHARED
  src/bag.cpp
  src/basics.cpp
  src/bringup.cpp
  src/container.cpp
  src/context.cpp
  src/executor.cpp
  src/loader.cpp
  src/mcap.cpp
  src/param_client.cpp
  src/param_server.cpp
  src/params.cpp
  src/probe.cpp
  src/raw_type.cpp
  src/ros_graph.cpp
  src/security.cpp
  src/shm_files.cpp
  src/transport.cpp)
add_library(iahrl::graph ALIAS iahrl_graph)
target_include_directories(iahrl_graph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iahrl_graph PUBLIC iahrl::interfaces fastrtps fastcdr
                                  PRIVATE yaml-cpp dl ZLIB::ZLIB OpenSSL::Crypto tinyxml2 PkgConfig::zstd PkgConfig::lz4
                                          iahrl_files iahrl_warnings)
# Next to the plugin index, which the loader finds through this library's location.
set_target_properties(iahrl_graph PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IAHRL_LIB_DIR})

# Compiled into every component library (see tools/cmake/IahrlComponents.cmake).
set(IAHRL_COMPONENT_ENTRY_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/component_entry.cpp
    CACHE INTERNAL "")
