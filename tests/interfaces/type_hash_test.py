#!/usr/bin/python3
"""tools/cmake/msg_meta.py's RIHS01 hashes on what idl/ has no example of: an empty message (rosidl's
one dummy member), `byte` (octet) and `bool`, against the hashes Jazzy's rosidl gives
std_msgs/msg/Empty, Byte and Bool (Empty and Bool as committed in RosLibRust/roslibrust, Jazzy
interfaces; Byte as rosidl_generator_type_description 4.6 computes it — roslibrust's differs, it
maps `byte` to uint8 where rosidl maps it to octet); and the FieldType of bounded strings, fixed
arrays and bounded or unbounded sequences."""
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(sys.argv[1], 'tools', 'cmake'))
import msg_meta  # noqa: E402

failed = []


def check(name, ok, detail=''):
    print(('ok: ' if ok else 'FAIL: ') + name + ('' if ok else ' ' + str(detail)))
    if not ok:
        failed.append(name)


with tempfile.TemporaryDirectory() as tmp:
    d = os.path.join(tmp, 'std_msgs', 'msg')
    os.makedirs(d)
    for name, text in {'Empty': '', 'Bool': 'bool data\n', 'Byte': 'byte data\n',
                       'Shapes': 'string<=4 name\nfloat64[9] k\nuint8[<=5] few\nstring<=4[] tags\n'
                                 'Bool[] flags\nchar c\nint32 CONSTANT=3\n'}.items():
        with open(os.path.join(d, name + '.msg'), 'w') as f:
            f.write(text)
    u = msg_meta.Universe({'std_msgs': d})
    expect = {
        'Empty': 'RIHS01_20b625256f32d5dbc0d04fee44f43c41e51c70d3502f84b4a08e7a9c26a96312',
        'Bool': 'RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9',
        'Byte': 'RIHS01_41e1a3345f73fe93ede006da826a6ee274af23dd4653976ff249b0f44e3e798f',
    }
    for name, want in expect.items():
        got = msg_meta.type_hash(u, 'std_msgs', name, {})
        check(f'std_msgs/msg/{name} hashes as in Jazzy', got == want, got)
    fields = {f['name']: f['type'] for f in
              msg_meta.type_description(u, 'std_msgs', 'Shapes', {})['fields']}
    check('string<=4: BOUNDED_STRING, string_capacity 4',
          fields['name'] == {'type_id': 21, 'capacity': 0, 'string_capacity': 4,
                             'nested_type_name': ''}, fields['name'])
    check('float64[9]: DOUBLE_ARRAY, capacity 9',
          fields['k']['type_id'] == 59 and fields['k']['capacity'] == 9, fields['k'])
    check('uint8[<=5]: UINT8_BOUNDED_SEQUENCE, capacity 5',
          fields['few']['type_id'] == 99 and fields['few']['capacity'] == 5, fields['few'])
    check('string<=4[]: BOUNDED_STRING_UNBOUNDED_SEQUENCE',
          fields['tags']['type_id'] == 165 and fields['tags']['string_capacity'] == 4,
          fields['tags'])
    check('Bool[]: NESTED_TYPE_UNBOUNDED_SEQUENCE naming std_msgs/msg/Bool',
          fields['flags'] == {'type_id': 145, 'capacity': 0, 'string_capacity': 0,
                              'nested_type_name': 'std_msgs/msg/Bool'}, fields['flags'])
    check('char is uint8 (rosidl maps .msg char to IDL uint8)', fields['c']['type_id'] == 3)
    check('constants are not fields', 'CONSTANT' not in fields)
    renamed = msg_meta.type_description(u, 'std_msgs', 'Shapes', {'std_msgs': 'other_msgs'})
    check('a distro variant hashes under the name peers know',
          renamed['type_name'] == 'other_msgs/msg/Shapes' and
          renamed['fields'][4]['type']['nested_type_name'] == 'other_msgs/msg/Bool')
    # An empty request or response (std_srvs/srv/Empty, Trigger's request) has the dummy member
    # in its generated type and its type description, as an empty message has.
    sd = os.path.join(tmp, 'std_srvs', 'srv')
    os.makedirs(sd)
    with open(os.path.join(sd, 'Trigger.srv'), 'w') as f:
        f.write('---\nbool success\nstring message\n')
    us = msg_meta.Universe({'std_srvs': os.path.join(tmp, 'std_srvs', 'msg')})
    halves = us.add_service('std_srvs', os.path.join(sd, 'Trigger.srv'))
    check('a service registers its request and response',
          halves == ['Trigger_Request', 'Trigger_Response'], halves)
    spec = us.get('std_srvs', 'Trigger_Request')
    check('an empty request is generated with the dummy member (an IDL struct needs one)',
          [(f.name, f.type.type) for f in spec.fields] ==
          [('structure_needs_at_least_one_member', 'uint8')], spec.fields)
    req = msg_meta.type_description(us, 'std_srvs', 'Trigger_Request', {})
    check('an empty request has the one uint8 dummy member',
          [(f['name'], f['type']['type_id']) for f in req['fields']] ==
          [('structure_needs_at_least_one_member', 3)], req['fields'])
    resp = msg_meta.type_description(us, 'std_srvs', 'Trigger_Response', {})
    check('a response with fields has no dummy member',
          [f['name'] for f in resp['fields']] == ['success', 'message'], resp['fields'])
sys.exit(1 if failed else 0)
