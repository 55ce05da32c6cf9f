# Interface packages, in dependency order. Each .msg file under <package>/msg/ becomes a C++
# type (see tools/cmake/IahrlInterfaces.cmake); add a package here with its DEPENDS.

add_library(iahrl_idl_headers INTERFACE)
target_include_directories(iahrl_idl_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support/include)
set(IAHRL_IDL_SUPPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/support/src/type_info.cpp)

# Standard ROS 2 packages (field for field as in ROS 2 Jazzy).
iahrl_add_interfaces(builtin_interfaces)
iahrl_add_interfaces(std_msgs DEPENDS builtin_interfaces)
iahrl_add_interfaces(geometry_msgs DEPENDS std_msgs)
iahrl_add_interfaces(nav_msgs DEPENDS geometry_msgs)
iahrl_add_interfaces(rosgraph_msgs DEPENDS builtin_interfaces)
iahrl_add_interfaces(rcl_interfaces DEPENDS builtin_interfaces)
iahrl_add_interfaces(rmw_dds_common)
# Humble's 24-byte Gid layout, registered under the same DDS type names as rmw_dds_common.
iahrl_add_interfaces(rmw_dds_common_humble DDS_PACKAGE rmw_dds_common)

# The project's own messages.
iahrl_add_interfaces(iahrl_msgs DEPENDS geometry_msgs)

iahrl_finalize_interfaces()
