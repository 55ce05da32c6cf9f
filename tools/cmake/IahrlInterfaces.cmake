# ROS 2 interface packages -> C++ type support, at build time, into the build tree.
#
#   iahrl_add_interfaces(<package>
#       [DIRECTORY <dir>]          # holds msg/*.msg and srv/*.srv (optional); default:
#                                  # ${CMAKE_CURRENT_SOURCE_DIR}/<package>
#       [DEPENDS <package>...]     # interface packages whose messages this one uses
#       [DDS_PACKAGE <name>]       # register types as <name>::msg::dds_::T_ (distro variants)
#       [NO_LAYOUT_CHECK])         # build the layout check as a separate target instead
#
# Pipeline per package:
#   1. `rosidl translate --to idl` (tools/cmake/msg_to_idl.py, which adds include guards) turns every msg/*.msg into <build>/interfaces/idl/<pkg>/msg/*.idl;
#   2. `fastddsgen -typeros2` compiles them to C++ (<pkg>/msg/T.h, TPubSubTypes.h), keeping only the
#      package's own files (fastddsgen also emits every included type);
#   3. tools/cmake/msg_meta.py writes the type table (names, sizes, ros2msg definitions, leaf
#      offsets) and static layout checks: a plain type whose sizeof differs from its XCDR1 size
#      fails the build with the type's name.
# A service srv/S.srv gives the two messages <pkg>::srv::S_Request and S_Response (DDS names
# <pkg>::srv::dds_::S_Request_ and ..._Response_, as rmw_fastrtps registers them), each with its
# own type table entry and RIHS01 hash, and one header <pkg>/srv/<snake_name>.hpp for both.
# Result: shared library target iahrl_<pkg> (alias iahrl::<pkg>) with the generated headers on its
# include path: <pkg>/msg/<snake_name>.hpp (class, type support, iahrl::idl::MsgTraits), as in
# ROS 2. Call iahrl_finalize_interfaces() once after the last package: it builds
# iahrl::interfaces, which lists every package's types (iahrl/idl/type_info.hpp).

set(IAHRL_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3, which has python3-rosidl")
find_program(IAHRL_FASTDDSGEN fastddsgen REQUIRED)
set(IAHRL_MSG_META ${CMAKE_CURRENT_LIST_DIR}/msg_meta.py)
set(IAHRL_MSG_TO_IDL ${CMAKE_CURRENT_LIST_DIR}/msg_to_idl.py)
set(IAHRL_RUN_QUIET ${CMAKE_CURRENT_LIST_DIR}/run_quiet.sh)

# rosidl's snake_case rule, as msg_meta.py applies it: PoseStamped -> pose_stamped.
function(_iahrl_snake_case out name)
  string(REGEX REPLACE "([a-z0-9])([A-Z])" "\\1_\\2" snake "${name}")
  string(REGEX REPLACE "([A-Z])([A-Z][a-z])" "\\1_\\2" snake "${snake}")
  string(TOLOWER "${snake}" snake)
  set(${out} ${snake} PARENT_SCOPE)
endfunction()

function(iahrl_add_interfaces pkg)
  cmake_parse_arguments(ARG "NO_LAYOUT_CHECK" "DIRECTORY;DDS_PACKAGE" "DEPENDS" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "iahrl_add_interfaces(${pkg}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_DIRECTORY)
    set(ARG_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${pkg})
  endif()
  file(GLOB msgs CONFIGURE_DEPENDS ${ARG_DIRECTORY}/msg/*.msg)
  file(GLOB srvs CONFIGURE_DEPENDS ${ARG_DIRECTORY}/srv/*.srv)
  if(NOT msgs)
    message(FATAL_ERROR "iahrl_add_interfaces(${pkg}): no .msg files in ${ARG_DIRECTORY}/msg")
  endif()
  foreach(dep IN LISTS ARG_DEPENDS)
    if(NOT TARGET iahrl_${dep})
      message(FATAL_ERROR "iahrl_add_interfaces(${pkg}): dependency '${dep}' is not an interface "
                          "package declared before it")
    endif()
  endforeach()

  set(root ${CMAKE_BINARY_DIR}/interfaces)
  set(idl_dir ${root}/idl/${pkg}/msg)
  set(gen_dir ${root}/cpp/${pkg}/msg)
  set(srv_idl_dir ${root}/idl/${pkg}/srv)
  set(srv_gen_dir ${root}/cpp/${pkg}/srv)
  set(tmp_dir ${root}/fastddsgen/${pkg})
  set(meta_dir ${root}/meta)

  # Transitive dependencies: their .msg directories (for msg_meta.py) and .idl files.
  set(all_deps ${ARG_DEPENDS})
  foreach(dep IN LISTS ARG_DEPENDS)
    get_property(sub GLOBAL PROPERTY IAHRL_IFACE_DEPS_${dep})
    list(APPEND all_deps ${sub})
  endforeach()
  list(REMOVE_DUPLICATES all_deps)
  set_property(GLOBAL PROPERTY IAHRL_IFACE_DEPS_${pkg} ${all_deps})
  set_property(GLOBAL PROPERTY IAHRL_IFACE_DIR_${pkg} ${ARG_DIRECTORY})
  set(msg_dir_args --msg-dir ${pkg}=${ARG_DIRECTORY}/msg)
  set(dep_inputs)
  foreach(dep IN LISTS all_deps)
    get_property(dir GLOBAL PROPERTY IAHRL_IFACE_DIR_${dep})
    get_property(dep_idls GLOBAL PROPERTY IAHRL_IFACE_IDLS_${dep})
    list(APPEND msg_dir_args --msg-dir ${dep}=${dir}/msg)
    list(APPEND dep_inputs ${dep_idls})
  endforeach()

  set(rel_msgs)
  set(idls)
  set(own_cpp)
  set(sources)
  set(traits)
  foreach(msg IN LISTS msgs)
    get_filename_component(name ${msg} NAME_WE)
    list(APPEND rel_msgs ${ARG_DIRECTORY}:msg/${name}.msg)
    list(APPEND idls ${idl_dir}/${name}.idl)
    foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
      list(APPEND own_cpp ${tmp_dir}/${name}${suffix})
    endforeach()
    list(APPEND sources ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.cxx)
    _iahrl_snake_case(snake ${name})
    list(APPEND traits ${gen_dir}/${snake}.hpp)
  endforeach()
  set(srv_own_cpp)
  foreach(srv IN LISTS srvs)
    get_filename_component(name ${srv} NAME_WE)
    list(APPEND rel_msgs ${ARG_DIRECTORY}:srv/${name}.srv)
    list(APPEND idls ${srv_idl_dir}/${name}.idl)
    foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
      list(APPEND srv_own_cpp ${tmp_dir}/${name}${suffix})
    endforeach()
    list(APPEND sources ${srv_gen_dir}/${name}.cxx ${srv_gen_dir}/${name}PubSubTypes.cxx)
    _iahrl_snake_case(snake ${name})
    list(APPEND traits ${srv_gen_dir}/${snake}.hpp)
  endforeach()
  set_property(GLOBAL PROPERTY IAHRL_IFACE_IDLS_${pkg} ${idls})
  set(gen_files)
  foreach(f IN LISTS own_cpp)
    get_filename_component(n ${f} NAME)
    list(APPEND gen_files ${gen_dir}/${n})
  endforeach()
  set(srv_copy)
  if(srvs)
    foreach(f IN LISTS srv_own_cpp)
      get_filename_component(n ${f} NAME)
      list(APPEND gen_files ${srv_gen_dir}/${n})
    endforeach()
    set(srv_copy COMMAND ${CMAKE_COMMAND} -E make_directory ${srv_gen_dir}
                 COMMAND ${CMAKE_COMMAND} -E copy_if_different ${srv_own_cpp} ${srv_gen_dir})
  endif()

  # 1. .msg -> .idl
  add_custom_command(
    OUTPUT ${idls}
    COMMAND ${IAHRL_PYTHON} ${IAHRL_MSG_TO_IDL} ${root}/idl/${pkg} ${pkg} ${rel_msgs}
    DEPENDS ${msgs} ${srvs} ${IAHRL_MSG_TO_IDL}
    COMMENT "rosidl translate: ${pkg}"
    VERBATIM)

  # 2. .idl -> C++ (generated in a scratch folder, own files copied out; -t keeps fastddsgen's
  #    preprocessed <Name>.idl.cc there too, not in /tmp where two builds on one machine clash)
  add_custom_command(
    OUTPUT ${gen_files}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${tmp_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${tmp_dir} ${gen_dir}
    COMMAND ${IAHRL_RUN_QUIET} ${IAHRL_FASTDDSGEN} -typeros2 -cs -replace -t ${tmp_dir} -d ${tmp_dir} -I ${root}/idl ${idls}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${own_cpp} ${gen_dir}
    ${srv_copy}
    DEPENDS ${idls} ${dep_inputs}
    COMMENT "fastddsgen: ${pkg}"
    VERBATIM)

  # 3. type table and layout checks
  set(meta_out ${meta_dir}/${pkg}/type_table.cpp ${meta_dir}/${pkg}/layout_model.cpp
               ${meta_dir}/${pkg}/layout_check.cpp ${traits})
  set(dds_args)
  if(ARG_DDS_PACKAGE)
    set(dds_args --dds-package ${ARG_DDS_PACKAGE})
  endif()
  add_custom_command(
    OUTPUT ${meta_out}
    COMMAND ${IAHRL_PYTHON} ${IAHRL_MSG_META} --package ${pkg} ${dds_args} --out-dir ${meta_dir}
            --cpp-dir ${root}/cpp ${msg_dir_args} ${msgs} ${srvs}
    DEPENDS ${msgs} ${srvs} ${dep_inputs} ${IAHRL_MSG_META}
    COMMENT "msg_meta: ${pkg}"
    VERBATIM)

  set_source_files_properties(${sources} PROPERTIES GENERATED TRUE COMPILE_OPTIONS "-w")
  add_library(iahrl_${pkg} SHARED ${sources} ${meta_dir}/${pkg}/type_table.cpp
                                  ${meta_dir}/${pkg}/layout_model.cpp)
  add_library(iahrl::${pkg} ALIAS iahrl_${pkg})
  target_include_directories(iahrl_${pkg} PUBLIC $<BUILD_INTERFACE:${root}/cpp>)
  target_link_libraries(iahrl_${pkg} PUBLIC iahrl_idl_headers fastrtps fastcdr)
  target_link_libraries(iahrl_${pkg} PRIVATE iahrl_warnings)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(iahrl_${pkg} PUBLIC iahrl_${dep})
  endforeach()
  set(check ${meta_dir}/${pkg}/layout_check.cpp)
  if(ARG_NO_LAYOUT_CHECK)
    # Built only on request (a test expects this build to fail for a padded type).
    add_library(iahrl_${pkg}_layout_check OBJECT EXCLUDE_FROM_ALL ${check})
    target_link_libraries(iahrl_${pkg}_layout_check PRIVATE iahrl_${pkg})
  else()
    target_sources(iahrl_${pkg} PRIVATE ${check})
    set_property(GLOBAL APPEND PROPERTY IAHRL_IFACE_PACKAGES ${pkg})
  endif()
endfunction()

# Builds iahrl::interfaces: every package declared so far (with layout checks) and the type table
# lookup of iahrl/idl/type_info.hpp.
function(iahrl_finalize_interfaces)
  get_property(pkgs GLOBAL PROPERTY IAHRL_IFACE_PACKAGES)
  set(decls "")
  set(calls "")
  foreach(pkg IN LISTS pkgs)
    string(APPEND decls "std::span<const TypeInfo> types_of_${pkg}();\n")
    string(APPEND calls "    for (const TypeInfo& t : types_of_${pkg}()) v.push_back(&t);\n")
  endforeach()
  set(out ${CMAKE_BINARY_DIR}/interfaces/meta/all_types.cpp)
  file(CONFIGURE OUTPUT ${out} CONTENT
"// generated by iahrl_finalize_interfaces(); do not edit
#include <vector>

#include \"iahrl/idl/type_info.hpp\"

namespace iahrl::idl {

${decls}
std::span<const TypeInfo* const> all_types() {
  static const std::vector<const TypeInfo*> types = [] {
    std::vector<const TypeInfo*> v;
${calls}    return v;
  }();
  return types;
}

}  // namespace iahrl::idl
")
  add_library(iahrl_interfaces SHARED ${out} ${IAHRL_IDL_SUPPORT_SOURCES})
  add_library(iahrl::interfaces ALIAS iahrl_interfaces)
  target_link_libraries(iahrl_interfaces PRIVATE iahrl_warnings)
  foreach(pkg IN LISTS pkgs)
    target_link_libraries(iahrl_interfaces PUBLIC iahrl_${pkg})
  endforeach()
endfunction()
