#!/usr/bin/python3
"""Generates the type table and layout checks of one ROS 2 interface package.

Reads the package's .msg and .srv files (and its dependencies' .msg files) with rosidl_adapter's
parser; a service S gives the two messages S_Request and S_Response (namespace srv). Writes,
into OUT_DIR/<package>/:
  type_table.cpp     the package's entries of iahrl::idl::TypeInfo: ROS and DDS names, whether
                     the type is plain, its C++ and XCDR1 sizes, the full ros2msg definition
                     (as rosbag2 writes it into MCAP schemas), the RIHS01 type hash (as Jazzy's
                     rosidl computes it) and, for plain types, every primitive leaf with its C++
                     and CDR offsets.
  layout_model.cpp   static_asserts that sizeof() of every plain generated class equals the size
                     computed here from natural alignment (keeps the offsets above honest).
  layout_check.cpp   static_asserts that sizeof() equals the XCDR1 size: a type whose C++ layout
                     has padding that CDR does not have fails the build, naming the type.
and, into CPP_DIR/<package>/msg/, one <snake_name>.hpp per message (as ROS 2 names them): the
generated class, its type support and iahrl::idl::MsgTraits<T> (plainness, type table entry);
into CPP_DIR/<package>/srv/, one <snake_name>.hpp per service with both messages' traits.

Usage: msg_meta.py --package P --out-dir D --cpp-dir C --msg-dir P=DIR [--msg-dir Q=DIR ...]
                   [--dds-package NAME] MSG_OR_SRV_FILE...
"""

import argparse
import hashlib
import json
import os
import re
import sys

from rosidl_adapter.parser import Field, Type, parse_message_file, parse_service_file

# primitive -> (C++ type, size in bytes, enum name of iahrl::idl::Prim)
PRIMITIVES = {
    'bool': ('bool', 1, 'kBool'),
    'byte': ('uint8_t', 1, 'kUint8'),
    'char': ('uint8_t', 1, 'kUint8'),
    'int8': ('int8_t', 1, 'kInt8'),
    'uint8': ('uint8_t', 1, 'kUint8'),
    'int16': ('int16_t', 2, 'kInt16'),
    'uint16': ('uint16_t', 2, 'kUint16'),
    'int32': ('int32_t', 4, 'kInt32'),
    'uint32': ('uint32_t', 4, 'kUint32'),
    'int64': ('int64_t', 8, 'kInt64'),
    'uint64': ('uint64_t', 8, 'kUint64'),
    'float32': ('float', 4, 'kFloat32'),
    'float64': ('double', 8, 'kFloat64'),
}
UNBOUNDED_PRIMITIVES = ('string', 'wstring')


def with_dummy_member(spec):
    """rosidl gives a message without fields (constants only) one uint8 member, in C++ and CDR."""
    if not spec.fields:
        spec.fields.append(Field(Type('uint8'), 'structure_needs_at_least_one_member'))
    return spec


class Universe:
    """All message specs reachable from one package, parsed on demand."""

    def __init__(self, msg_dirs):
        self.msg_dirs = msg_dirs
        self.specs = {}
        self.texts = {}
        self.kinds = {}  # (pkg, name) -> 'srv' for a service's request or response

    def add_service(self, pkg, path):
        """Registers S_Request and S_Response of srv file `path`; returns their names."""
        srv = parse_service_file(pkg, path)
        with open(path, encoding='utf-8') as f:
            request_text, response_text = re.split(r'^---[ \t]*$\n?', f.read(), maxsplit=1,
                                                   flags=re.M)
        names = []
        for spec, text in ((srv.request, request_text), (srv.response, response_text)):
            key = (pkg, spec.base_type.type)
            # an empty request or response gets the dummy member too, as rosidl gives it
            self.specs[key], self.texts[key], self.kinds[key] = with_dummy_member(spec), text, 'srv'
            names.append(spec.base_type.type)
        return names

    def kind(self, pkg, name):
        return self.kinds.get((pkg, name), 'msg')

    def get(self, pkg, name):
        key = (pkg, name)
        if key not in self.specs:
            if pkg not in self.msg_dirs:
                sys.exit(f'msg_meta: {pkg}/msg/{name} is used but package {pkg} is not a '
                         f'dependency (add it to DEPENDS)')
            path = os.path.join(self.msg_dirs[pkg], name + '.msg')
            if not os.path.exists(path):
                sys.exit(f'msg_meta: {path}: no such message')
            self.specs[key] = with_dummy_member(parse_message_file(pkg, path))
            with open(path, encoding='utf-8') as f:
                self.texts[key] = f.read()
        return self.specs[key]

    def nested(self, field_type, context_pkg):
        pkg = field_type.pkg_name or context_pkg
        return self.get(pkg, field_type.type)


def is_plain(u, spec):
    for f in spec.fields:
        t = f.type
        if t.is_array and (t.array_size is None or t.is_upper_bound):
            return False
        if t.is_primitive_type():
            if t.type in UNBOUNDED_PRIMITIVES:
                return False
        elif not is_plain(u, u.nested(t, spec.base_type.pkg_name)):
            return False
    return True


def cpp_layout(u, spec):
    """(size, alignment) of the generated C++ class under natural alignment."""
    off, align = 0, 1
    for f in spec.fields:
        t = f.type
        if t.is_primitive_type():
            size = a = PRIMITIVES[t.type][1]
        else:
            size, a = cpp_layout(u, u.nested(t, spec.base_type.pkg_name))
        n = t.array_size if t.is_array else 1
        off = (off + a - 1) // a * a + size * n
        align = max(align, a)
    return (off + align - 1) // align * align, align


def leaves(u, spec, prefix, cpp_base, cdr_pos, out):
    """Appends (path, prim, cpp_offset, cdr_offset, count) for every primitive leaf.

    C++: members at natural alignment, nested classes aligned to their strictest member and
    padded to a multiple of it. XCDR1: each primitive aligned to its own size measured from the
    start of the payload, nested structs neither aligned nor padded. Returns the CDR end.
    """
    cpp_off = 0
    for f in spec.fields:
        t = f.type
        n = t.array_size if t.is_array else 1
        name = prefix + f.name
        if t.is_primitive_type():
            size = PRIMITIVES[t.type][1]
            cpp_off = (cpp_off + size - 1) // size * size
            cdr_pos = (cdr_pos + size - 1) // size * size
            out.append((name, PRIMITIVES[t.type][2], cpp_base + cpp_off, cdr_pos, n))
            cpp_off += size * n
            cdr_pos += size * n
        else:
            sub = u.nested(t, spec.base_type.pkg_name)
            size, a = cpp_layout(u, sub)
            cpp_off = (cpp_off + a - 1) // a * a
            for i in range(n):
                sub_name = f'{name}[{i}].' if t.is_array else name + '.'
                cdr_pos = leaves(u, sub, sub_name, cpp_base + cpp_off + i * size, cdr_pos, out)
            cpp_off += size * n
    return cdr_pos


def dependencies(u, spec):
    deps = set()
    for f in spec.fields:
        if not f.type.is_primitive_type():
            pkg = f.type.pkg_name or spec.base_type.pkg_name
            deps.add(f'{pkg}/{f.type.type}')
    return sorted(deps)


def definition(u, pkg, name, rename):
    """The ros2msg schema text: the root .msg, then every dependency once, depth first.

    `rename` maps a build package to the package name ROS tools know (distro variants).
    """
    u.get(pkg, name)
    out = [u.texts[(pkg, name)]]
    seen = set()

    def visit(p, n):
        for dep in dependencies(u, u.get(p, n)):
            if dep in seen:
                continue
            seen.add(dep)
            dp, dn = dep.split('/')
            u.get(dp, dn)
            out.append('\n' + '=' * 80 + '\nMSG: ' + rename.get(dp, dp) + '/' + dn + '\n' +
                       u.texts[(dp, dn)])
            visit(dp, dn)

    visit(pkg, name)
    return ''.join(out)


# type_description_interfaces/msg/FieldType ids of the .msg primitives (rosidl_adapter maps `char`
# to IDL uint8 and `byte` to octet); a fixed array adds 48, a bounded sequence 96, a sequence 144.
FIELD_TYPE_IDS = {
    'int8': 2, 'uint8': 3, 'char': 3, 'int16': 4, 'uint16': 5, 'int32': 6, 'uint32': 7,
    'int64': 8, 'uint64': 9, 'float32': 10, 'float64': 11, 'bool': 15, 'byte': 16,
    'string': 17, 'wstring': 18,
}
NESTED_TYPE_ID, BOUNDED_STRING_ID, BOUNDED_WSTRING_ID = 1, 21, 22


def type_description(u, pkg, name, rename):
    """The type's entry of a type_description_interfaces/TypeDescription, without default values
    (what REP 2011's RIHS01 hashes): its name and, per field, the FieldType."""
    spec = u.get(pkg, name)
    fields = []
    for f in spec.fields:
        t = f.type
        if t.is_primitive_type():
            base = FIELD_TYPE_IDS[t.type]
            if t.type in UNBOUNDED_PRIMITIVES and t.string_upper_bound:
                base = BOUNDED_STRING_ID if t.type == 'string' else BOUNDED_WSTRING_ID
            nested = ''
        else:
            base = NESTED_TYPE_ID
            dp = t.pkg_name or pkg
            nested = f'{rename.get(dp, dp)}/msg/{t.type}'
        capacity = 0
        if t.is_array:
            if t.is_upper_bound:
                base, capacity = base + 96, t.array_size
            elif t.array_size:
                base, capacity = base + 48, t.array_size
            else:
                base += 144
        string_capacity = (t.string_upper_bound or 0) if t.is_primitive_type() else 0
        fields.append({'name': f.name,
                       'type': {'type_id': base, 'capacity': capacity,
                                'string_capacity': string_capacity, 'nested_type_name': nested}})
    if not fields:  # rosidl gives an empty message this one member
        fields.append({'name': 'structure_needs_at_least_one_member',
                       'type': {'type_id': FIELD_TYPE_IDS['uint8'], 'capacity': 0,
                                'string_capacity': 0, 'nested_type_name': ''}})
    return {'type_name': f'{rename.get(pkg, pkg)}/{u.kind(pkg, name)}/{name}', 'fields': fields}


def type_hash(u, pkg, name, rename):
    """RIHS01_<sha256>: the SHA-256 of the canonical JSON of the type's description and of every
    type it refers to (transitively, sorted by name), with Python's default separators."""
    referenced, todo = {}, [(pkg, name)]
    while todo:
        p, n = todo.pop()
        for dep in dependencies(u, u.get(p, n)):
            dp, dn = dep.split('/')
            if (dp, dn) not in referenced and (dp, dn) != (pkg, name):
                referenced[(dp, dn)] = type_description(u, dp, dn, rename)
                todo.append((dp, dn))
    doc = {'type_description': type_description(u, pkg, name, rename),
           'referenced_type_descriptions': sorted(referenced.values(),
                                                  key=lambda d: d['type_name'])}
    text = json.dumps(doc, ensure_ascii=True, allow_nan=False, separators=(', ', ': '),
                      sort_keys=False)
    return 'RIHS01_' + hashlib.sha256(text.encode('utf-8')).hexdigest()


def snake_case(name):
    """EgoState -> ego_state, PoseStamped -> pose_stamped (rosidl's rule)."""
    return re.sub(r'(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])', '_', name).lower()


def c_string(text):
    """A C++ string literal for arbitrary text, split into lines for readability."""
    parts = []
    for line in text.splitlines(keepends=True):
        esc = line.replace('\\', '\\\\').replace('"', '\\"').replace('\n', '\\n')
        parts.append(f'"{esc}"')
    return '\n      '.join(parts) if parts else '""'


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--package', required=True)
    ap.add_argument('--dds-package', default=None)
    ap.add_argument('--out-dir', required=True)
    ap.add_argument('--cpp-dir', required=True)
    ap.add_argument('--msg-dir', action='append', default=[])
    ap.add_argument('msgs', nargs='+')
    args = ap.parse_args()

    msg_dirs = dict(d.split('=', 1) for d in args.msg_dir)
    u = Universe(msg_dirs)
    pkg = args.package
    dds_pkg = args.dds_package or pkg
    # (kind, type name, file stem): a message is one entry, a service two
    entries_in = []
    for path in args.msgs:
        stem = os.path.splitext(os.path.basename(path))[0]
        if path.endswith('.srv'):
            entries_in += [('srv', n, stem) for n in u.add_service(pkg, path)]
        else:
            entries_in.append(('msg', stem, stem))
    out_dir = os.path.join(args.out_dir, pkg)
    os.makedirs(out_dir, exist_ok=True)

    includes, model, check, table, entries = [], [], [], [], []
    for kind, name, stem in entries_in:
        spec = u.get(pkg, name)
        plain = is_plain(u, spec)
        cls = f'{pkg}::{kind}::{name}'
        for inc in (f'#include "{pkg}/{kind}/{stem}.h"', f'#include "{pkg}/{kind}/{stem}PubSubTypes.h"'):
            if inc not in includes:
                includes.append(inc)
        cpp_size, cpp_align, cdr_size, fields = 0, 0, 0, []
        if plain:
            cpp_size, cpp_align = cpp_layout(u, spec)
            cdr_size = leaves(u, spec, '', 0, 0, fields)
            model.append(f'static_assert(sizeof({cls}) == {cpp_size}, "{pkg}/{kind}/{name}: '
                         f'sizeof differs from the natural-alignment model of msg_meta.py");')
            model.append(f'static_assert(alignof({cls}) == {cpp_align}, "{pkg}/{kind}/{name}: '
                         f'alignof differs from the natural-alignment model of msg_meta.py");')
            check.append(f'static_assert(sizeof({cls}) == {cdr_size}, "{pkg}/{kind}/{name}: C++ '
                         f'layout has padding: sizeof is {cpp_size} bytes but the XCDR1 size is '
                         f'{cdr_size}; reorder or widen its fields");')
            rows = ',\n'.join(f'    {{"{p}", Prim::{k}, {co}, {do}, {n}}}'
                              for p, k, co, do, n in fields)
            table.append(f'const Field k{name}Fields[] = {{\n{rows}\n}};')
        else:
            table.append(f'const std::span<const Field> k{name}Fields{{}};')
        defn = c_string(definition(u, pkg, name, {pkg: dds_pkg}))
        rihs = type_hash(u, pkg, name, {pkg: dds_pkg})
        table.append(
            f'eprosima::fastdds::dds::TopicDataType* make_{name}() {{\n'
            f'  auto* t = new Guarded<{cls}PubSubType>();\n'
            f'  t->setName("{dds_pkg}::{kind}::dds_::{name}_");\n'
            f'  return t;\n}}')
        entries.append(
            f'  {{"{dds_pkg}/{kind}/{name}", "{dds_pkg}::{kind}::dds_::{name}_", "{pkg}", '
            f'{str(plain).lower()}, {cpp_size}, {cpp_align}, {cdr_size},\n      {defn},\n'
            f'      "{rihs}", k{name}Fields, &make_{name}}}')

    header = ('// generated by tools/cmake/msg_meta.py from idl/' + pkg + '; do not edit\n')
    headers = {}  # (kind, stem) -> traits of the file's types
    for index, (kind, name, stem) in enumerate(entries_in):
        plain = is_plain(u, u.get(pkg, name))
        headers.setdefault((kind, stem), []).append(
            f'template <>\nstruct MsgTraits<{pkg}::{kind}::{name}> {{\n'
            f'  using PubSubType = {pkg}::{kind}::{name}PubSubType;\n'
            f'  static constexpr bool plain = {str(plain).lower()};\n'
            f'  static const TypeInfo& info() {{ return types_of_{pkg}()[{index}]; }}\n'
            '};\n')
    for (kind, stem), traits in headers.items():
        text = (header + '#pragma once\n\n#include <span>\n\n#include "iahrl/idl/type_info.hpp"\n'
                f'#include "{pkg}/{kind}/{stem}.h"\n#include "{pkg}/{kind}/{stem}PubSubTypes.h"\n\n'
                'namespace iahrl::idl {\n\n'
                f'std::span<const TypeInfo> types_of_{pkg}();\n\n' + '\n'.join(traits) +
                '\n}  // namespace iahrl::idl\n')
        traits_dir = os.path.join(args.cpp_dir, pkg, kind)
        os.makedirs(traits_dir, exist_ok=True)
        with open(os.path.join(traits_dir, snake_case(stem) + '.hpp'), 'w', encoding='utf-8') as f:
            f.write(text)
    with open(os.path.join(out_dir, 'layout_model.cpp'), 'w', encoding='utf-8') as f:
        f.write(header + '\n'.join(i for i in includes if 'PubSub' not in i) + '\n\n' +
                '\n'.join(model) + '\n')
    with open(os.path.join(out_dir, 'layout_check.cpp'), 'w', encoding='utf-8') as f:
        f.write(header + '\n'.join(i for i in includes if 'PubSub' not in i) + '\n\n' +
                '\n'.join(check) + '\n')
    with open(os.path.join(out_dir, 'type_table.cpp'), 'w', encoding='utf-8') as f:
        f.write(header + '#include "iahrl/idl/guarded_type.hpp"\n#include "iahrl/idl/type_info.hpp"\n\n' +
                '\n'.join(includes) +
                '\n\nnamespace iahrl::idl {\nnamespace {\n\n' + '\n\n'.join(table) +
                '\n\nconst TypeInfo kTypes[] = {\n' + ',\n'.join(entries) +
                '\n};\n\n}  // namespace\n\n'
                f'std::span<const TypeInfo> types_of_{pkg}() {{ return kTypes; }}\n\n'
                '}  // namespace iahrl::idl\n')


if __name__ == '__main__':
    main()
