#!/usr/bin/python3
"""idl/iahrl_msgs is a valid ROS 2 interface package: package.xml parses with catkin_pkg, it is
an ament_cmake member of rosidl_interface_packages, every .msg parses with rosidl's parser, and
every package a message uses is declared in package.xml and in the ROS CMakeLists.txt."""

import os
import re
import sys

from catkin_pkg.package import parse_package
from rosidl_adapter.parser import parse_message_file

root = sys.argv[1]
pkg_dir = os.path.join(root, 'idl', 'iahrl_msgs')
failures = []

pkg = parse_package(os.path.join(pkg_dir, 'package.xml'))
pkg.validate()
if pkg.name != 'iahrl_msgs':
    failures.append(f'package name is {pkg.name}')
if pkg.get_build_type() != 'ament_cmake':
    failures.append(f'build type is {pkg.get_build_type()}')
if 'rosidl_interface_packages' not in [g.name for g in pkg.member_of_groups]:
    failures.append('not a member of rosidl_interface_packages')
declared = {d.name for d in pkg.build_depends + pkg.exec_depends}

with open(os.path.join(pkg_dir, 'CMakeLists.txt'), encoding='utf-8') as f:
    cmake = f.read()
m = re.search(r'DEPENDENCIES([^)]*)\)', cmake)
cmake_deps = set(m.group(1).split()) if m else set()

msgs = sorted(n for n in os.listdir(os.path.join(pkg_dir, 'msg')) if n.endswith('.msg'))
used = set()
for name in msgs:
    spec = parse_message_file('iahrl_msgs', os.path.join(pkg_dir, 'msg', name))
    for field in spec.fields:
        if not field.type.is_primitive_type() and field.type.pkg_name != 'iahrl_msgs':
            used.add(field.type.pkg_name)
for dep in sorted(used):
    if dep not in declared:
        failures.append(f'messages use {dep}, which package.xml does not declare')
    if dep not in cmake_deps:
        failures.append(f'messages use {dep}, which CMakeLists.txt DEPENDENCIES lacks')

for f in failures:
    print('FAIL', f)
print(f'{len(msgs) if not failures else 0} passed, {len(failures)} failed')
sys.exit(1 if failures else 0)
