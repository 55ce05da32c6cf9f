#!/usr/bin/python3
"""`rosidl translate --to idl` for one package, then include guards on every output.

rosidl's .idl files have no include guards; fastddsgen's preprocessor then sees a type twice
when two includes of a file meet (ParticipantEntitiesInfo -> NodeEntitiesInfo -> Gid, and Gid).

Usage: msg_to_idl.py OUTPUT_DIR PACKAGE DIR:msg/A.msg [DIR:srv/B.srv ...]
(a .srv becomes srv/B.idl with the structs B_Request and B_Response)
"""

import contextlib
import io
import os
import sys

from rosidl_cli.cli import main as rosidl_main


def main():
    out_dir, pkg, inputs = sys.argv[1], sys.argv[2], sys.argv[3:]
    log = io.StringIO()
    with contextlib.redirect_stdout(log):
        sys.argv = ['rosidl', 'translate', '--to', 'idl', '-o', out_dir, pkg] + inputs
        status = rosidl_main()
    if status:
        sys.stderr.write(log.getvalue())
        return status
    for spec in inputs:
        rel = spec.split(':')[-1]
        kind = os.path.basename(os.path.dirname(rel))  # msg or srv
        name = os.path.splitext(os.path.basename(rel))[0]
        path = os.path.join(out_dir, kind, name + '.idl')
        with open(path, encoding='utf-8') as f:
            text = f.read()
        guard = f'{pkg}__{kind}__{name}__IDL_'.upper()
        with open(path, 'w', encoding='utf-8') as f:
            f.write(f'#ifndef {guard}\n#define {guard}\n{text}\n#endif  // {guard}\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
